#include "engine/eigen_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "engine/errors.h"

namespace adam {
namespace {

// Backward-stable QR: residuals of order n * eps * ||A||.
constexpr double kResidualTolerance = 1e-12;

Eigen::MatrixXd RandomMatrix(int n, unsigned seed) {
  std::srand(seed);
  return Eigen::MatrixXd::Random(n, n);
}

std::vector<std::complex<double>> Sorted(const Eigen::VectorXcd& values) {
  std::vector<std::complex<double>> sorted(values.data(), values.data() + values.size());
  std::sort(sorted.begin(), sorted.end(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return sorted;
}

class EigenBackendTest : public ::testing::TestWithParam<EigenBackend> {};

TEST_P(EigenBackendTest, RotationScalingHasConjugatePair) {
  Eigen::MatrixXd a(2, 2);
  a << -0.3, -2.0, 2.0, -0.3;  // eigenvalues -0.3 +- 2i
  const EigenDecomposition dut = ComputeEigenDecomposition(a, GetParam());
  const auto sorted = Sorted(dut.values);
  EXPECT_NEAR(std::abs(sorted[0] - std::complex<double>(-0.3, -2.0)), 0.0, kResidualTolerance);
  EXPECT_NEAR(std::abs(sorted[1] - std::complex<double>(-0.3, 2.0)), 0.0, kResidualTolerance);
}

TEST_P(EigenBackendTest, EigenpairsSatisfyDefinitionWithUnitVectors) {
  const Eigen::MatrixXd a = RandomMatrix(60, 7);
  const EigenDecomposition dut = ComputeEigenDecomposition(a, GetParam());
  const Eigen::MatrixXcd ac = a.cast<std::complex<double>>();
  for (Eigen::Index j = 0; j < a.rows(); ++j) {
    const Eigen::VectorXcd residual = ac * dut.vectors.col(j) - dut.values(j) * dut.vectors.col(j);
    EXPECT_LT(residual.norm(), kResidualTolerance * a.norm()) << "eigenpair " << j;
    EXPECT_NEAR(dut.vectors.col(j).norm(), 1.0, kResidualTolerance);
  }
}

TEST_P(EigenBackendTest, EigenvaluesOnlyMatchFullDecomposition) {
  const Eigen::MatrixXd a = RandomMatrix(30, 11);
  const auto full = Sorted(ComputeEigenDecomposition(a, GetParam()).values);
  const auto only = Sorted(ComputeEigenvalues(a, GetParam()));
  for (std::size_t j = 0; j < full.size(); ++j) {
    EXPECT_NEAR(std::abs(full[j] - only[j]), 0.0, kResidualTolerance * a.norm());
  }
}

TEST_P(EigenBackendTest, RejectsNonSquareAndNonFinite) {
  EXPECT_THROW(ComputeEigenDecomposition(Eigen::MatrixXd::Zero(2, 3), GetParam()),
               std::invalid_argument);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(3, 3);
  a(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ComputeEigenDecomposition(a, GetParam()), NumericalError);
  EXPECT_THROW(ComputeEigenvalues(a, GetParam()), NumericalError);
}

INSTANTIATE_TEST_SUITE_P(Backends, EigenBackendTest,
                         ::testing::Values(EigenBackend::kLapack,
                                           EigenBackend::kEigen));

TEST(EigenDecomposition, BackendsAgree) {
  const Eigen::MatrixXd a = RandomMatrix(80, 3);
  const auto lapack = Sorted(ComputeEigenvalues(a, EigenBackend::kLapack));
  const auto eigen = Sorted(ComputeEigenvalues(a, EigenBackend::kEigen));
  for (std::size_t j = 0; j < lapack.size(); ++j) {
    EXPECT_NEAR(std::abs(lapack[j] - eigen[j]), 0.0, 1e-10 * a.norm());
  }
}

}  // namespace
}  // namespace adam
