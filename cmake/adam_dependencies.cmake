# The libraries adam's layers build on: found by the main project and by tests/fuzz, whose
# clang build links the main build's layer libraries and so needs the same imported targets.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS
  cvode nvecserial sunmatrixdense sunlinsoldense sunmatrixsparse sunlinsolklu)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# The JSON documents (outputs/, and their tests), the deck hash in them, the command line.
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CLI11 2.1 REQUIRED CONFIG)
# MATLAB .mat exports (adam export); Debian's libmatio-dev ships a pkg-config file only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# LAPACK and BLAS from OpenBLAS, on purpose: Debian's reference (netlib) build, which the
# system alternatives may point at, is several times slower on the dense eigendecompositions
# the root locus lives on (tools/bench/bench_eigen.cc). adam links libopenblas itself, so the
# choice does not depend on update-alternatives; engine/eigen_analysis.cc pins OpenBLAS to one
# thread per calling thread.
set(BLA_VENDOR OpenBLAS)
find_package(LAPACK REQUIRED)
