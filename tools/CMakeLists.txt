# The CLI's commands are a library so that tests can drive them in process; main.cc only maps
# errors to exit codes.
file(GLOB ADAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/analyses/*.cc)
list(REMOVE_ITEM ADAM_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
add_library(adam_cli ${ADAM_CLI_SOURCES})
target_link_libraries(adam_cli PUBLIC adam_inputs adam_outputs CLI11::CLI11)
# adam envelope on MPI (tools/cli/envelope.h); without it the envelope runs serially.
find_package(MPI COMPONENTS CXX QUIET)
option(ADAM_MPI "Run adam envelope on MPI (OpenMPI)" ${MPI_CXX_FOUND})
if(ADAM_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "ADAM_MPI is ON but no MPI was found (apt-get install libopenmpi-dev openmpi-bin)")
  endif()
  target_link_libraries(adam_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(adam_cli PRIVATE ADAM_HAVE_MPI)
endif()
# `adam --version` names the commit too when built from a git checkout (as of configure time;
# empty otherwise). Only command_line.cc sees it, so a new commit recompiles one file.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ADAM_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_property(SOURCE cli/command_line.cc APPEND PROPERTY COMPILE_DEFINITIONS
             ADAM_GIT_DESCRIBE="${ADAM_GIT_DESCRIBE}")
add_executable(adam cli/main.cc)
target_link_libraries(adam PRIVATE adam_cli)
if(ADAM_PYTHON)
  add_subdirectory(python)
endif()

# Benchmarks are built on request (`cmake --build build --target benchmarks`), not by `all`:
# the test suite does not need them, and CI builds `all` twice.
file(GLOB ADAM_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
add_custom_target(benchmarks)
foreach(bench_source ${ADAM_BENCHMARKS})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} EXCLUDE_FROM_ALL ${bench_source})
  target_link_libraries(${bench_name} PRIVATE adam_models)
  add_dependencies(benchmarks ${bench_name})
endforeach()
# The streaming and time-domain benchmarks write result files.
target_link_libraries(bench_streaming PRIVATE adam_outputs)
target_link_libraries(bench_time_domain PRIVATE adam_outputs)
# The fit benchmark reads the shipped decks.
target_link_libraries(bench_fits PRIVATE adam_inputs)
target_compile_definitions(bench_fits PRIVATE ADAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The envelope benchmark runs adam envelope under mpirun.
target_compile_definitions(bench_envelope PRIVATE ADAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           ADAM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(bench_envelope adam)
