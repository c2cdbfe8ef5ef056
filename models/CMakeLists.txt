file(GLOB ADAM_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(adam_models ${ADAM_MODELS_SOURCES})
target_link_libraries(adam_models PUBLIC adam_engine)
