# The Python module: build/tools/python/adam/ is an importable package (PYTHONPATH=build/tools/python)
# and installs into lib/python3.X/dist-packages/adam.
pybind11_add_module(adam_python MODULE adam_module.cc)
# The layer libraries are linked into the module, a shared object.
set_target_properties(adam_engine adam_models adam_inputs adam_outputs adam_cli PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(adam_python PRIVATE adam_cli)
set_target_properties(adam_python PROPERTIES OUTPUT_NAME _adam
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/adam)
configure_file(adam/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/adam/__init__.py COPYONLY)
# Debian's python3 looks in /usr/local/lib/python3.X/dist-packages: the default prefix.
set(ADAM_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where `cmake --install` puts the Python package adam (relative to the prefix)")
install(TARGETS adam_python LIBRARY DESTINATION ${ADAM_PYTHON_INSTALL_DIR}/adam)
install(FILES adam/__init__.py DESTINATION ${ADAM_PYTHON_INSTALL_DIR}/adam)
