cmake_minimum_required(VERSION 3.20)
# -O2, not CMake's -O3: -O3 costs about half as much compile time again on this Eigen-heavy
# code (lyapunov.cc: 33 against 21 CPU-s), and the heavy numerical kernels are LAPACK's and
# SUNDIALS', compiled elsewhere.
set(CMAKE_C_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
project(adam VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ADAM_WERROR "Treat warnings as errors" OFF)
option(ADAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The demo (tools/setup.sh demo) builds the CLI alone, without GoogleTest.
option(ADAM_BUILD_TESTS "Build the test suite (needs GoogleTest)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12's middle-end -Wuse-after-free fires inside Eigen's aligned allocator (Memory.h) after
# inlining, where system-header suppression no longer applies; it is a known false positive.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  add_compile_options(-Wno-use-after-free)
endif()
if(ADAM_WERROR)
  add_compile_options(-Werror)
endif()
if(ADAM_SANITIZE)
  # UBSan without its null, alignment and vptr checks, which instrument every reference and
  # member access and more than double the compile time of Eigen code (lyapunov.cc at -O1: 35
  # CPU-s with ASan, 84 with all of UBSan). A null dereference still faults under ASan, x86-64
  # tolerates misalignment and Eigen allocates aligned; adam's few casts are static.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment,vptr
                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # The sanitizers' instrumentation makes GCC 12 report -Wmaybe-uninitialized inside
  # libstdc++'s std::function (used by <regex>); the unsanitized -Werror build keeps the check.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/adam_dependencies.cmake)
include(cmake/adam_python.cmake)
# The Python module (tools/python) is built for the first python3 with numpy, when pybind11 is
# there. Not under the sanitizers: the interpreter would need their runtimes preloaded.
if(NOT ADAM_SANITIZE)
  adam_find_python(ADAM_NUMPY_PYTHON numpy)
  if(ADAM_NUMPY_PYTHON)
    set(PYBIND11_FINDPYTHON ON)
    set(Python_EXECUTABLE ${ADAM_NUMPY_PYTHON})
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
option(ADAM_PYTHON "Build the Python module adam (pybind11)" ${pybind11_FOUND})
if(ADAM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# The version string written into every result file as provenance.
add_compile_definitions(ADAM_VERSION="${PROJECT_VERSION}")

# One library per layer; each links only the layers it may use (docs/ARCHITECTURE.md),
# so an include across the layering fails to build.
add_subdirectory(engine)
add_subdirectory(models)
add_subdirectory(inputs)
add_subdirectory(outputs)
add_subdirectory(tools)
# The lower layers as imported targets for the deck reader's fuzz target (tests/fuzz), which
# compiles only inputs/ with clang and links these libraries.
export(TARGETS adam_engine adam_models NAMESPACE adam::
       FILE ${PROJECT_BINARY_DIR}/adam_lower_layers.cmake)

# The library that programs link: headers under include/adam/, find_package(adam) and
# adam::adam (cmake/adam_package.cmake; examples/consumer uses it).
include(cmake/adam_package.cmake)

if(ADAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
