file(GLOB ADAM_OUTPUTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(adam_outputs ${ADAM_OUTPUTS_SOURCES})
# The OP4 writer shares the format description of inputs/op4_format.h with the reader.
# nlohmann-json writes the JSON documents; OpenSSL's libcrypto hashes the deck they are of;
# matio writes the .mat exports.
target_link_libraries(adam_outputs PUBLIC adam_models adam_inputs
                      PRIVATE hdf5::hdf5 nlohmann_json::nlohmann_json OpenSSL::Crypto PkgConfig::MATIO)
