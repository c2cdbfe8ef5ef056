#pragma once
// Eigenvalues and right eigenvectors of a real square matrix.
//
// Two backends compute the same decomposition: LAPACK dgeev (the default; measured faster than
// Eigen::EigenSolver by tools/bench/bench_eigen.cc at 100 and 400 states with OpenBLAS) and
// Eigen's EigenSolver. Neither sorts: the order is whatever the Hessenberg QR produces, so
// callers that follow eigenvalues over a parameter must match them (engine/root_locus.h).
#include <Eigen/Dense>

namespace adam {

enum class EigenBackend { kLapack, kEigen };

struct EigenDecomposition {
  Eigen::VectorXcd values;   // lambda_i; a complex pair is stored as adjacent conjugates
  Eigen::MatrixXcd vectors;  // column i: right eigenvector of lambda_i, unit 2-norm
};

// Throws std::invalid_argument if a is not square, NumericalError if a has a non-finite entry
// or the QR iteration does not converge.
EigenDecomposition ComputeEigenDecomposition(const Eigen::MatrixXd& a,
                                             EigenBackend backend = EigenBackend::kLapack);

// Eigenvalues only (cheaper: no back-substitution for the vectors).
Eigen::VectorXcd ComputeEigenvalues(const Eigen::MatrixXd& a,
                                    EigenBackend backend = EigenBackend::kLapack);

}  // namespace adam
