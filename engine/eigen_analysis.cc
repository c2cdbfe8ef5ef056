#include "engine/eigen_analysis.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/errors.h"

// LAPACK's real nonsymmetric eigensolver (Fortran calling convention; the trailing hidden
// arguments are the lengths of the two character arguments).
extern "C" void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a,
                       const int* lda, double* wr, double* wi, double* vl, const int* ldvl,
                       double* vr, const int* ldvr, double* work, const int* lwork, int* info,
                       std::size_t jobvl_len, std::size_t jobvr_len);

extern "C" void dgesvd_(const char* jobu, const char* jobvt, const int* m, const int* n,
                        double* a, const int* lda, double* s, double* u, const int* ldu,
                        double* vt, const int* ldvt, double* work, const int* lwork, int* info,
                        std::size_t jobu_len, std::size_t jobvt_len);

// OpenBLAS's thread count (CMakeLists.txt links OpenBLAS on purpose).
extern "C" void openblas_set_num_threads(int num_threads);

namespace adam {
namespace {

using Complex = std::complex<double>;

// Inverse iteration: a converged eigenpair has ||B z - theta z|| below this times ||B||_F
// (B the balanced A); a few hundred eps is what dgeev's own backward error allows.
constexpr double kResidualTolerance = 1e-13;
constexpr int kIterationsPerShift = 4;
constexpr int kShifts = 2;
// An iteration that reduces the residual by less than this factor is not converging usefully.
constexpr double kStagnation = 0.1;
// Predictions within this relative distance of each other form one group of the inverse
// subspace iteration (one shift, one LU).
constexpr double kGroupRadius = 0.05;
// Predictions nearer than this relative floor (times the largest) count as at the origin.
constexpr double kDistanceFloor = 1e-8;

// Orthonormal basis of the columns of x (thin Q of a Householder QR).
Eigen::MatrixXcd Orthonormalize(const Eigen::MatrixXcd& x) {
  const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(x);
  return qr.householderQ() * Eigen::MatrixXcd::Identity(x.rows(), x.cols());
}

// The k = x.cols() eigenpairs of b nearest the shift, by inverse subspace iteration from x and
// Rayleigh-Ritz, re-shifting to the Ritz values' mean when convergence is slow; false if the
// residuals do not reach kResidualTolerance.
bool InverseSubspaceIteration(const Eigen::MatrixXcd& b, double norm, Complex shift,
                              Eigen::MatrixXcd x, EigenDecomposition* result) {
  const Eigen::Index n = b.rows(), k = x.cols();
  const Eigen::MatrixXcd identity = Eigen::MatrixXcd::Identity(n, n);
  double previous_worst = std::numeric_limits<double>::infinity();
  for (int s = 0; s < kShifts; ++s) {
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(b - shift * identity);
    for (int iteration = 0; iteration < kIterationsPerShift; ++iteration) {
      const Eigen::MatrixXcd y = lu.solve(x);
      if (!y.allFinite()) break;  // the shift hit an eigenvalue: re-shift
      const Eigen::MatrixXcd q = Orthonormalize(y);
      const Eigen::MatrixXcd bq = b * q;
      const Eigen::MatrixXcd h = q.adjoint() * bq;
      Eigen::VectorXcd theta(k);
      Eigen::MatrixXcd coefficients(k, k);
      if (k == 1) {
        theta(0) = h(0, 0);
        coefficients(0, 0) = 1.0;
      } else {
        const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ritz(h);
        if (ritz.info() != Eigen::Success) return false;
        theta = ritz.eigenvalues();
        coefficients = ritz.eigenvectors();
      }
      Eigen::MatrixXcd z = q * coefficients;
      const Eigen::MatrixXcd residual = bq * coefficients - z * theta.asDiagonal();
      double worst = 0.0;  // the largest residual relative to ||B||
      for (Eigen::Index j = 0; j < k; ++j) {
        worst = std::max(worst, residual.col(j).norm() / (norm * z.col(j).norm()));
      }
      if (worst <= kResidualTolerance) {
        result->values = theta;
        result->vectors = std::move(z);
        return true;
      }
      // A cluster the subspace cannot separate converges at a ratio near 1: give up early
      // rather than spend more than the full decomposition that replaces this.
      if (iteration > 0 && worst > kStagnation * previous_worst) return false;
      previous_worst = worst;
      x = q;
      shift = theta.mean();
    }
    shift += 1e-9 * (std::abs(shift) + 1e-6 * norm);  // off an exact hit of an eigenvalue
  }
  return false;
}

// A real matrix's real eigenvalue comes out of complex arithmetic with an imaginary part of
// round-off size, of either sign; dgeev returns it exactly real, with a real eigenvector, and so
// must this (the sign of Im decides which member of a pair is reported).
void SnapToReal(double tolerance, Complex* value, Eigen::Ref<Eigen::VectorXcd> vector) {
  if (std::abs(value->imag()) > tolerance) return;
  *value = value->real();
  Eigen::Index largest = 0;
  vector.cwiseAbs().maxCoeff(&largest);
  const Complex phase = std::conj(vector(largest)) / std::abs(vector(largest));
  vector = (vector * phase).real().cast<Complex>().normalized();
}

// Predictions grouped by single linkage within kGroupRadius (relative): each group shares one
// shift of the inverse iteration.
std::vector<std::vector<int>> GroupPredictions(const Eigen::VectorXcd& predicted) {
  const int k = static_cast<int>(predicted.size());
  const double floor = kDistanceFloor * predicted.cwiseAbs().maxCoeff() +
                       std::numeric_limits<double>::min();
  std::vector<int> group(k);
  std::iota(group.begin(), group.end(), 0);
  for (bool merged = true; merged;) {
    merged = false;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const double radius =
            kGroupRadius * (std::max(std::abs(predicted(i)), std::abs(predicted(j))) + floor);
        if (group[i] != group[j] && std::abs(predicted(i) - predicted(j)) <= radius) {
          const int from = std::max(group[i], group[j]), to = std::min(group[i], group[j]);
          std::replace(group.begin(), group.end(), from, to);
          merged = true;
        }
      }
    }
  }
  std::map<int, std::vector<int>> members;
  for (int i = 0; i < k; ++i) members[group[i]].push_back(i);
  std::vector<std::vector<int>> groups;
  for (auto& [id, list] : members) groups.push_back(std::move(list));
  return groups;
}


// One OpenBLAS thread per calling thread: adam runs its own threads across speeds and fits,
// so OpenBLAS's pool would oversubscribe the cores, and a single-threaded call gives the same
// bits whatever the number of adam threads. (At the sizes adam decomposes, dgeev's Hessenberg QR
// gains little from BLAS threads anyway.)
void UseOneBlasThreadPerCaller() {
  static const bool pinned = (openblas_set_num_threads(1), true);
  (void)pinned;
}

void CheckInput(const Eigen::MatrixXd& a) {
  if (a.rows() != a.cols()) {
    std::ostringstream msg;
    msg << "ComputeEigenDecomposition: matrix is " << a.rows() << "x" << a.cols()
        << ", expected a square matrix";
    throw std::invalid_argument(msg.str());
  }
  if (!a.allFinite()) {
    throw NumericalError("eigen analysis: matrix has a non-finite entry (NaN or Inf)");
  }
}

void ThrowNotConverged(int info, Eigen::Index n) {
  std::ostringstream msg;
  msg << "eigen analysis: QR iteration did not converge (LAPACK dgeev info " << info << ", "
      << n << " states)";
  throw NumericalError(msg.str());
}

// Runs dgeev on a copy of a; vr receives LAPACK's packed real eigenvector layout when wanted.
void RunDgeev(const Eigen::MatrixXd& a, bool want_vectors, Eigen::VectorXd* wr,
              Eigen::VectorXd* wi, Eigen::MatrixXd* vr) {
  UseOneBlasThreadPerCaller();
  const int n = static_cast<int>(a.rows());
  Eigen::MatrixXd work_matrix = a;
  wr->resize(n);
  wi->resize(n);
  const char jobvl = 'N', jobvr = want_vectors ? 'V' : 'N';
  const int ldvr = want_vectors ? n : 1, one = 1;
  vr->resize(ldvr, want_vectors ? n : 1);
  double dummy_vl = 0.0, work_size = 0.0;
  int lwork = -1, info = 0;
  const int lda = n > 0 ? n : 1;
  dgeev_(&jobvl, &jobvr, &n, work_matrix.data(), &lda, wr->data(), wi->data(), &dummy_vl, &one,
         vr->data(), &ldvr, &work_size, &lwork, &info, 1, 1);
  lwork = static_cast<int>(work_size);
  std::vector<double> work(static_cast<std::size_t>(lwork > 1 ? lwork : 1));
  dgeev_(&jobvl, &jobvr, &n, work_matrix.data(), &lda, wr->data(), wi->data(), &dummy_vl, &one,
         vr->data(), &ldvr, work.data(), &lwork, &info, 1, 1);
  if (info != 0) ThrowNotConverged(info, n);
}

EigenDecomposition DecomposeWithLapack(const Eigen::MatrixXd& a) {
  Eigen::VectorXd wr, wi;
  Eigen::MatrixXd vr;
  RunDgeev(a, true, &wr, &wi, &vr);
  const Eigen::Index n = a.rows();
  EigenDecomposition result;
  result.values.resize(n);
  result.vectors.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    result.values(j) = {wr(j), wi(j)};
    if (wi(j) == 0.0) {
      result.vectors.col(j) = vr.col(j).cast<std::complex<double>>();
    } else if (wi(j) > 0.0) {
      // dgeev stores a pair as (Re v, Im v) in columns j and j+1.
      result.vectors.col(j).real() = vr.col(j);
      result.vectors.col(j).imag() = vr.col(j + 1);
    } else {
      result.vectors.col(j) = result.vectors.col(j - 1).conjugate();
    }
  }
  return result;
}

EigenDecomposition DecomposeWithEigen(const Eigen::MatrixXd& a) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, true);
  if (solver.info() != Eigen::Success) ThrowNotConverged(static_cast<int>(solver.info()), a.rows());
  return {solver.eigenvalues(), solver.eigenvectors()};
}

}  // namespace

EigenDecomposition ComputeEigenDecomposition(const Eigen::MatrixXd& a, EigenBackend backend) {
  CheckInput(a);
  EigenDecomposition result =
      backend == EigenBackend::kLapack ? DecomposeWithLapack(a) : DecomposeWithEigen(a);
  for (Eigen::Index j = 0; j < result.vectors.cols(); ++j) result.vectors.col(j).normalize();
  return result;
}

RealEigenBasis ComputeRealEigenBasis(const Eigen::MatrixXd& a) {
  CheckInput(a);
  RealEigenBasis result;
  RunDgeev(a, true, &result.real_parts, &result.imag_parts, &result.basis);
  return result;
}

Eigen::VectorXcd ComputeEigenvalues(const Eigen::MatrixXd& a, EigenBackend backend) {
  CheckInput(a);
  if (backend == EigenBackend::kEigen) {
    Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
    if (solver.info() != Eigen::Success) {
      ThrowNotConverged(static_cast<int>(solver.info()), a.rows());
    }
    return solver.eigenvalues();
  }
  Eigen::VectorXd wr, wi;
  Eigen::MatrixXd vr;
  RunDgeev(a, false, &wr, &wi, &vr);
  Eigen::VectorXcd values(a.rows());
  for (Eigen::Index j = 0; j < a.rows(); ++j) values(j) = {wr(j), wi(j)};
  return values;
}

std::vector<std::complex<double>> PolynomialRoots(std::vector<double> coefficients) {
  std::vector<std::complex<double>> roots;
  while (coefficients.size() > 1 && coefficients.back() == 0.0) {
    coefficients.pop_back();
    roots.push_back(0.0);
  }
  const Eigen::Index degree = static_cast<Eigen::Index>(coefficients.size()) - 1;
  if (degree <= 0) return roots;
  // First row -c_i / c_0, ones below the diagonal.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(degree, degree);
  for (Eigen::Index j = 0; j < degree; ++j) {
    companion(0, j) = -coefficients[static_cast<std::size_t>(j) + 1] / coefficients[0];
  }
  companion.bottomLeftCorner(degree - 1, degree - 1).setIdentity();
  const Eigen::VectorXcd eigenvalues = ComputeEigenvalues(companion);
  roots.insert(roots.end(), eigenvalues.data(), eigenvalues.data() + eigenvalues.size());
  return roots;
}

Eigen::VectorXd BalancingScales(Eigen::MatrixXd m) {
  const Eigen::Index n = m.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double column = m.col(i).cwiseAbs().sum() - std::abs(m(i, i));
      const double row = m.row(i).cwiseAbs().sum() - std::abs(m(i, i));
      if (column == 0.0 || row == 0.0) continue;
      double f = 1.0, c = column, r = row;
      for (; c < r / 2.0; c *= 2.0, r /= 2.0) f *= 2.0;
      for (; c >= 2.0 * r; c /= 2.0, r *= 2.0) f /= 2.0;
      if (c + r >= 0.95 * (column + row)) continue;   // dgebal's test: worth a sweep more
      d(i) *= f;
      m.col(i) *= f;
      m.row(i) /= f;
      changed = true;
    }
  }
  return d;
}

bool ComputeEigenpairsNear(const Eigen::MatrixXd& a, const Eigen::VectorXcd& predicted,
                         const Eigen::MatrixXcd& start, EigenDecomposition* result) {
  const Eigen::VectorXd d = BalancingScales(a);
  const Eigen::MatrixXcd b =
      (d.cwiseInverse().asDiagonal() * a * d.asDiagonal()).cast<Complex>();
  const double norm = b.norm();
  const std::vector<std::vector<int>> groups =
      GroupPredictions(predicted);
  const Eigen::Index k = predicted.size();
  result->values.resize(k);
  result->vectors.resize(a.rows(), k);
  Eigen::Index column = 0;
  for (const std::vector<int>& group : groups) {
    Eigen::MatrixXcd x(a.rows(), static_cast<Eigen::Index>(group.size()));
    Complex shift = 0.0;
    for (std::size_t g = 0; g < group.size(); ++g) {
      x.col(g) = d.cwiseInverse().asDiagonal() * start.col(group[g]);
      shift += predicted(group[g]) / static_cast<double>(group.size());
    }
    EigenDecomposition pairs;
    if (!InverseSubspaceIteration(b, norm, shift, std::move(x), &pairs)) return false;
    for (Eigen::Index j = 0; j < pairs.values.size(); ++j, ++column) {
      result->values(column) = pairs.values(j);
      result->vectors.col(column) = (d.asDiagonal() * pairs.vectors.col(j)).normalized();
      SnapToReal(kResidualTolerance * norm, &result->values(column),
                 result->vectors.col(column));
    }
  }
  return true;
}

RightSingularVectors ComputeRightSingularVectors(const Eigen::MatrixXd& a) {
  if (a.size() == 0) {
    throw std::invalid_argument("ComputeRightSingularVectors: the matrix is empty");
  }
  if (!a.allFinite()) {
    throw NumericalError("singular value decomposition: matrix has a non-finite entry");
  }
  UseOneBlasThreadPerCaller();
  const int m = static_cast<int>(a.rows()), n = static_cast<int>(a.cols());
  const int k = std::min(m, n), one = 1;
  Eigen::MatrixXd work_matrix = a, vt(k, n);
  RightSingularVectors result;
  result.values.resize(k);
  const char jobu = 'N', jobvt = 'S';
  double dummy_u = 0.0, work_size = 0.0;
  int lwork = -1, info = 0;
  dgesvd_(&jobu, &jobvt, &m, &n, work_matrix.data(), &m, result.values.data(), &dummy_u, &one,
          vt.data(), &k, &work_size, &lwork, &info, 1, 1);
  lwork = static_cast<int>(work_size);
  std::vector<double> work(static_cast<std::size_t>(lwork > 1 ? lwork : 1));
  dgesvd_(&jobu, &jobvt, &m, &n, work_matrix.data(), &m, result.values.data(), &dummy_u, &one,
          vt.data(), &k, work.data(), &lwork, &info, 1, 1);
  if (info != 0) {
    throw NumericalError("singular value decomposition: LAPACK dgesvd did not converge (info " +
                         std::to_string(info) + ", " + std::to_string(m) + "x" +
                         std::to_string(n) + ")");
  }
  result.vectors = vt.transpose();
  return result;
}

}  // namespace adam
