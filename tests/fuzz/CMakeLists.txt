# The deck reader's libFuzzer target (deck_reader_fuzz.cc), a project of its own because it is
# built with clang (tools/setup.sh fuzz does all of this):
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DADAM_BUILD_DIR=$PWD/build
# Only the code under test (inputs/) and the target are compiled here, instrumented; engine/
# and models/ are the GCC build's libraries (the same libstdc++), imported from ADAM_BUILD_DIR.
cmake_minimum_required(VERSION 3.20)
project(adam_fuzz LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang's libFuzzer: configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(ADAM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(ADAM_BUILD_DIR "" CACHE PATH "A build of adam's main project from this source tree")
if(NOT EXISTS ${ADAM_BUILD_DIR}/adam_lower_layers.cmake)
  message(FATAL_ERROR "ADAM_BUILD_DIR='${ADAM_BUILD_DIR}' is not a configured build of adam")
endif()
# The imported libraries carry their source tree's include path: it must be this one.
load_cache(${ADAM_BUILD_DIR} READ_WITH_PREFIX ADAM_BUILD_ CMAKE_HOME_DIRECTORY)
if(NOT ADAM_BUILD_CMAKE_HOME_DIRECTORY STREQUAL ADAM_SOURCE_DIR)
  message(FATAL_ERROR "ADAM_BUILD_DIR was configured from ${ADAM_BUILD_CMAKE_HOME_DIRECTORY}, "
                      "not from ${ADAM_SOURCE_DIR}")
endif()

include(${ADAM_SOURCE_DIR}/cmake/adam_dependencies.cmake)
include(${ADAM_BUILD_DIR}/adam_lower_layers.cmake)

# The deck writer is not under test (and ReadDeck does not use it).
file(GLOB inputs_sources CONFIGURE_DEPENDS ${ADAM_SOURCE_DIR}/inputs/*.cc)
list(FILTER inputs_sources EXCLUDE REGEX "/deck_writer\\.cc$")

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
add_executable(deck_reader_fuzz deck_reader_fuzz.cc ${inputs_sources})
# No NDEBUG: Eigen's index checks in the reader stay on and abort on an out-of-range access.
target_compile_options(deck_reader_fuzz PRIVATE ${fuzz_flags} -O1 -g -fno-omit-frame-pointer
                       -Wall -Wextra)
target_link_options(deck_reader_fuzz PRIVATE ${fuzz_flags})
target_compile_definitions(deck_reader_fuzz PRIVATE ADAM_SOURCE_DIR="${ADAM_SOURCE_DIR}")
target_include_directories(deck_reader_fuzz PRIVATE ${ADAM_SOURCE_DIR})
# adam::models: the GCC build's library as its export names it (EXPORT_NAME models).
target_link_libraries(deck_reader_fuzz PRIVATE adam::models yaml-cpp hdf5::hdf5)
