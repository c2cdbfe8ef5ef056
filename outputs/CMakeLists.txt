file(GLOB ADAM_OUTPUTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(adam_outputs ${ADAM_OUTPUTS_SOURCES})
target_link_libraries(adam_outputs PUBLIC adam_models PRIVATE hdf5::hdf5)
