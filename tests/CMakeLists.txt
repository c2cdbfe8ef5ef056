include(GoogleTest)

# One test executable per test file; each layer's tests link that layer only.
function(adam_layer_tests layer library)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cc)
  foreach(test_source ${test_sources})
    get_filename_component(test_name ${test_source} NAME_WE)
    add_executable(${layer}_${test_name} ${test_source})
    target_link_libraries(${layer}_${test_name} PRIVATE ${library} ${ARGN} GTest::gtest_main)
    target_compile_definitions(${layer}_${test_name} PRIVATE
      ADAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ADAM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${layer}_${test_name} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

adam_layer_tests(engine adam_engine)
adam_layer_tests(models adam_models)
adam_layer_tests(inputs adam_inputs hdf5::hdf5)
adam_layer_tests(outputs adam_outputs hdf5::hdf5)
adam_layer_tests(tools adam_inputs adam_outputs)
