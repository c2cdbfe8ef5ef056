#include "engine/discretize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/errors.h"

namespace adam {
namespace {

// Scaling and squaring with a degree-13 Pade approximant is backward stable to a few units of
// round-off in ||A T||; the entries below are O(1), so 20 eps covers the squarings.
constexpr double kPi = 3.14159265358979323846;
constexpr double kRoundOff = 20 * std::numeric_limits<double>::epsilon();

TEST(DiscretizeZeroOrderHold, DoubleIntegratorMatchesClosedForm) {
  const double T = 0.37;
  const ZeroOrderHold dut = DiscretizeZeroOrderHold(
      (Eigen::Matrix2d() << 0, 1, 0, 0).finished(), Eigen::Vector2d(0, 1), T);
  // Phi = [[1, T], [0, 1]], Gamma = [T^2 / 2, T]: A is singular, so A^-1 (Phi - I) B fails here.
  EXPECT_NEAR(dut.Phi(0, 0), 1.0, kRoundOff);
  EXPECT_NEAR(dut.Phi(0, 1), T, kRoundOff);
  EXPECT_NEAR(dut.Phi(1, 0), 0.0, kRoundOff);
  EXPECT_NEAR(dut.Phi(1, 1), 1.0, kRoundOff);
  EXPECT_NEAR(dut.Gamma(0, 0), T * T / 2, kRoundOff);
  EXPECT_NEAR(dut.Gamma(1, 0), T, kRoundOff);
  EXPECT_EQ(dut.period_s, T);
}

TEST(DiscretizeZeroOrderHold, FirstOrderLagMatchesClosedForm) {
  const double tau = 0.05, T = 0.02;
  const ZeroOrderHold dut = DiscretizeZeroOrderHold(Eigen::MatrixXd::Constant(1, 1, -1 / tau),
                                                    Eigen::MatrixXd::Constant(1, 1, 1 / tau), T);
  // x' = (u - x) / tau: Phi = e^(-T/tau), Gamma = 1 - e^(-T/tau) (unit DC gain).
  EXPECT_NEAR(dut.Phi(0, 0), std::exp(-T / tau), kRoundOff);
  EXPECT_NEAR(dut.Gamma(0, 0), -std::expm1(-T / tau), kRoundOff);
}

TEST(DiscretizeZeroOrderHold, LightlyDampedModeMatchesClosedForm) {
  const double w = 2 * kPi * 5.0, zeta = 0.02, T = 0.01;
  const double wd = w * std::sqrt(1 - zeta * zeta), decay = std::exp(-zeta * w * T);
  const double c = std::cos(wd * T), s = std::sin(wd * T);
  // x = [q, q'], q'' + 2 zeta w q' + w^2 q = w^2 u.
  Eigen::Matrix2d A;
  A << 0, 1, -w * w, -2 * zeta * w;
  const Eigen::Vector2d B(0, w * w);
  Eigen::Matrix2d phi;
  phi << c + zeta * w / wd * s, s / wd, -w * w / wd * s, c - zeta * w / wd * s;
  phi *= decay;
  // A is invertible here, so Gamma = A^-1 (Phi - I) B is an independent check.
  const Eigen::Vector2d gamma = A.inverse() * (phi - Eigen::Matrix2d::Identity()) * B;
  const ZeroOrderHold dut = DiscretizeZeroOrderHold(A, B, T);
  // Entries scale with w (~31): compare relative to each matrix's largest entry.
  EXPECT_LT((dut.Phi - phi).cwiseAbs().maxCoeff(), kRoundOff * phi.cwiseAbs().maxCoeff());
  EXPECT_LT((dut.Gamma - gamma).cwiseAbs().maxCoeff(), kRoundOff * gamma.cwiseAbs().maxCoeff());
}

TEST(DiscretizeZeroOrderHold, RejectsMismatchedSizesAndBadPeriods) {
  try {
    DiscretizeZeroOrderHold(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 1), 0.1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("B is 3x1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DiscretizeZeroOrderHold(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), 0.0),
               std::invalid_argument);
  EXPECT_THROW(DiscretizeZeroOrderHold(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1),
                                       std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

TEST(DiscretizeZeroOrderHold, OverflowThrowsNumericalError) {
  try {
    DiscretizeZeroOrderHold(Eigen::MatrixXd::Constant(1, 1, 1000.0),
                            Eigen::MatrixXd::Constant(1, 1, 1.0), 1.0);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("e^(A T) is not finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace adam
