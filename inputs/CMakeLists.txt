file(GLOB ADAM_INPUTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(adam_inputs ${ADAM_INPUTS_SOURCES})
target_link_libraries(adam_inputs PUBLIC adam_models PRIVATE yaml-cpp hdf5::hdf5)
