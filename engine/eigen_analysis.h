#pragma once
// Eigenvalues and right eigenvectors of a real square matrix, and right singular vectors.
// Callers outside the engine's own solvers use these rather than Eigen's decompositions:
// besides being the faster and better balanced ones, each instantiation of Eigen's EigenSolver
// or BDCSVD costs a translation unit 10 to 100 s of compile time.
//
// Two backends compute the same decomposition: LAPACK dgeev (the default) and Eigen's
// EigenSolver. LAPACK is OpenBLAS's, linked on purpose (CMakeLists.txt) and run on one thread
// per calling thread. Measured by tools/bench/bench_eigen.cc (2 shared and busy cores), with
// eigenvectors: at 400 states OpenBLAS's dgeev took 188-225 ms, 3.0-4.2 times faster than Eigen;
// Debian's reference LAPACK took 1010-1035 ms, 0.63-0.68 times Eigen's speed. LAPACK is also the accurate one on badly scaled matrices: dgeev
// balances first, EigenSolver does not, and on a Pade companion form (states q .. q''' of very
// different size) EigenSolver's eigenvalues were off by 3e-9 relative where dgeev's agree with
// the equivalent Roger form to 1e-12. Neither sorts: the order is whatever the Hessenberg QR
// produces, so callers that follow eigenvalues over a parameter must match them
// (engine/root_locus.h).
#include <complex>
#include <vector>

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

// A Q = Q T with T real block diagonal, from one LAPACK dgeev: a 1 x 1 block lambda_i for a
// real eigenvalue (imag_parts[i] = 0), and for a pair sigma +- i omega at i, i + 1 (omega =
// imag_parts[i] > 0 = -imag_parts[i + 1]) the block [[sigma, omega], [-omega, sigma]], with
// columns i, i + 1 of Q the real and imaginary parts of the eigenvector of sigma + i omega
// (unit 2-norm together). So (T z)_i = real_parts[i] z_i + imag_parts[i] z_partner(i), with
// partner(i) the other index of i's pair (i itself for a real eigenvalue).
struct RealEigenBasis {
  Eigen::VectorXd real_parts, imag_parts;
  Eigen::MatrixXd basis;   // Q
};
RealEigenBasis ComputeRealEigenBasis(const Eigen::MatrixXd& a);

// The eigenpairs of a near `targets` (one per target; `start` holds a starting vector for
// each, such as the eigenvector at a nearby parameter), in no particular order: inverse
// subspace iteration on the balanced matrix, one complex LU per group of nearby targets, then
// O(n^2) per iteration and vector, and Rayleigh-Ritz on the group. A real eigenvalue comes
// back exactly real, with a real eigenvector, as from dgeev. False (the caller decomposes in
// full) when the residuals do not reach a few hundred eps ||A|| or stop improving: a cluster
// of nearly equal eigenvalues that no subspace of the group's size separates.
bool ComputeEigenpairsNear(const Eigen::MatrixXd& a, const Eigen::VectorXcd& targets,
                           const Eigen::MatrixXcd& start, EigenDecomposition* pairs);

// Eigenvalues only (cheaper: no back-substitution for the vectors).
Eigen::VectorXcd ComputeEigenvalues(const Eigen::MatrixXd& a,
                                    EigenBackend backend = EigenBackend::kLapack);

// The singular values (descending) and right singular vectors (columns of V, min(m, n) of
// them) of an m x n matrix, by LAPACK dgesvd: what a subspace method needs, without the left
// vectors. Throws NumericalError if a has a non-finite entry or the iteration does not
// converge; std::invalid_argument for an empty matrix.
struct RightSingularVectors {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
};
RightSingularVectors ComputeRightSingularVectors(const Eigen::MatrixXd& a);

// Diagonal d with D^-1 M D balanced (off-diagonal row and column 1-norms within a factor 2),
// in powers of 2 so that the similarity is exact: the scaling loop of LAPACK's dgebal. Rows or
// columns without off-diagonal entries keep d = 1. For methods that work on M themselves
// (a matrix exponential, inverse iteration) what dgeev does inside.
Eigen::VectorXd BalancingScales(Eigen::MatrixXd m);

// Roots of the polynomial c_0 x^n + ... + c_n (descending coefficients, c_0 != 0): exact zeros
// for trailing zero coefficients, the rest as eigenvalues of the companion matrix (LAPACK, so
// complex roots come in exact conjugate pairs).
std::vector<std::complex<double>> PolynomialRoots(std::vector<double> coefficients);

}  // namespace adam
