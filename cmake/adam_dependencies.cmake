# The libraries adam's layers build on: found by the main project, by tests/fuzz, whose clang
# build links the main build's layer libraries and so needs the same imported targets, and by
# the installed package (adamConfig.cmake), whose static libraries link them too. There a
# missing library makes find_package(adam) fail and name it, rather than stop the consumer's
# configuration.
macro(adam_find_dependency)
  if(ADAM_FINDING_PACKAGE)
    find_dependency(${ARGV})
  else()
    find_package(${ARGV} REQUIRED)
  endif()
endmacro()

adam_find_dependency(Eigen3 3.4 NO_MODULE)
adam_find_dependency(SUNDIALS 6.4 CONFIG COMPONENTS
  cvode nvecserial sunmatrixdense sunlinsoldense sunmatrixsparse sunlinsolklu)
adam_find_dependency(HDF5 COMPONENTS C)
adam_find_dependency(yaml-cpp)
adam_find_dependency(Threads)
# The JSON documents (outputs/, and their tests) and the deck hash in them.
adam_find_dependency(nlohmann_json 3.11 CONFIG)
adam_find_dependency(OpenSSL COMPONENTS Crypto)
# MATLAB .mat exports (adam export); Debian's libmatio-dev ships a pkg-config file only.
adam_find_dependency(PkgConfig)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# The command line is not part of the installed library.
if(NOT ADAM_FINDING_PACKAGE)
  find_package(CLI11 2.1 REQUIRED CONFIG)
endif()
# LAPACK and BLAS from OpenBLAS, on purpose: Debian's reference (netlib) build, which the
# system alternatives may point at, is several times slower on the dense eigendecompositions
# the root locus lives on (tools/bench/bench_eigen.cc). adam links libopenblas itself, so the
# choice does not depend on update-alternatives; engine/eigen_analysis.cc pins OpenBLAS to one
# thread per calling thread.
set(BLA_VENDOR OpenBLAS)
adam_find_dependency(LAPACK)
