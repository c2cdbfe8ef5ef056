# Installation: the layer libraries, their headers under include/adam/<layer>/, and a CMake
# package (lib/cmake/adam) so that a program needs only
#   find_package(adam REQUIRED)
#   target_link_libraries(app PRIVATE adam::adam)
# and includes <adam/engine/simulator.h>. adam::adam is every layer below the CLI; the layers are
# also there alone (adam::engine, adam::models, adam::inputs, adam::outputs).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(ADAM_LAYERS engine models inputs outputs)
# Headers that name a third-party library's types inside an implementation (SUNDIALS' N_Vector,
# yaml-cpp's nodes) stay private: no installed header includes them.
set(ADAM_PRIVATE_HEADERS engine/sundials_vector_kernels.h inputs/yaml_entry.h)

add_library(adam_library INTERFACE)
target_link_libraries(adam_library INTERFACE adam_outputs)
set_target_properties(adam_library PROPERTIES EXPORT_NAME adam)
add_library(adam::adam ALIAS adam_library)

foreach(layer IN LISTS ADAM_LAYERS)
  set_target_properties(adam_${layer} PROPERTIES EXPORT_NAME ${layer})
  file(GLOB layer_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
       ${PROJECT_SOURCE_DIR}/${layer}/*.h)
  list(REMOVE_ITEM layer_headers ${ADAM_PRIVATE_HEADERS})
  list(TRANSFORM layer_headers PREPEND ${PROJECT_SOURCE_DIR}/)
  install(FILES ${layer_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/adam/${layer})
endforeach()

set(ADAM_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/adam)
install(TARGETS adam_engine adam_models adam_inputs adam_outputs adam_library
        EXPORT adamTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS adam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT adamTargets NAMESPACE adam:: DESTINATION ${ADAM_PACKAGE_DIR})
configure_package_config_file(cmake/adamConfig.cmake.in
  ${PROJECT_BINARY_DIR}/adamConfig.cmake INSTALL_DESTINATION ${ADAM_PACKAGE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/adamConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/adamConfig.cmake ${PROJECT_BINARY_DIR}/adamConfigVersion.cmake
        cmake/adam_dependencies.cmake DESTINATION ${ADAM_PACKAGE_DIR})
