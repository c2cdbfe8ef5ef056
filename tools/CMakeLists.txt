# The CLI's commands are a library so that tests can drive them in process; main.cc only maps
# errors to exit codes.
file(GLOB ADAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
list(REMOVE_ITEM ADAM_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
add_library(adam_cli ${ADAM_CLI_SOURCES})
target_link_libraries(adam_cli PUBLIC adam_inputs adam_outputs)
add_executable(adam cli/main.cc)
target_link_libraries(adam PRIVATE adam_cli)

file(GLOB ADAM_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
foreach(bench_source ${ADAM_BENCHMARKS})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE adam_models)
  # A sanitized build exists to run the tests; its benchmark timings would mean nothing.
  if(ADAM_SANITIZE)
    set_target_properties(${bench_name} PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endforeach()
# The streaming benchmark writes result files.
target_link_libraries(bench_streaming PRIVATE adam_outputs)
