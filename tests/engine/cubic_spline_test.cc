#include "engine/cubic_spline.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace adam {
namespace {

constexpr double kRoundOff = 1e-12;

TEST(CubicSpline, NotAKnotReproducesCubicsExactly) {
  // Unequal spacing on purpose; two functions share the abscissae.
  const std::vector<double> x = {0.0, 0.3, 0.5, 1.1, 1.6, 2.0};
  auto f = [](double t) { return 2.0 - t + 0.5 * t * t - 0.7 * t * t * t; };
  auto df = [](double t) { return -1.0 + t - 2.1 * t * t; };
  Eigen::MatrixXd values(x.size(), 2);
  for (std::size_t i = 0; i < x.size(); ++i) values.row(i) << f(x[i]), 3.0 * x[i];
  const CubicSpline dut(x, values);
  for (double t : {0.0, 0.1, 0.45, 0.8, 1.59, 2.0, 2.2 /* extrapolated */}) {
    EXPECT_NEAR(dut.Evaluate(t)(0), f(t), kRoundOff) << t;
    EXPECT_NEAR(dut.Derivative(t)(0), df(t), 1e-11) << t;
    EXPECT_NEAR(dut.Evaluate(t)(1), 3.0 * t, kRoundOff) << t;
  }
}

TEST(CubicSpline, ErrorFallsAsFourthPowerOfSpacing) {
  auto max_error = [](int n) {
    std::vector<double> x(n);
    Eigen::MatrixXd values(n, 1);
    for (int i = 0; i < n; ++i) {
      x[i] = 2.0 * i / (n - 1);
      values(i, 0) = std::sin(x[i]);
    }
    const CubicSpline dut(x, values);
    double worst = 0.0;
    for (int j = 0; j <= 1000; ++j) {
      const double t = 2.0 * j / 1000;
      worst = std::max(worst, std::abs(dut.Evaluate(t)(0) - std::sin(t)));
    }
    return worst;
  };
  // Halving h must cut the error by about 2^4 = 16; allow 12 for pre-asymptotic terms.
  EXPECT_GT(max_error(11) / max_error(21), 12.0);
}

TEST(CubicSpline, FewPointsGiveLineAndParabola) {
  const CubicSpline line({1.0, 3.0}, (Eigen::MatrixXd(2, 1) << 1.0, 5.0).finished());
  EXPECT_NEAR(line.Evaluate(2.5)(0), 4.0, kRoundOff);
  const CubicSpline parabola({0.0, 1.0, 3.0}, (Eigen::MatrixXd(3, 1) << 0.0, 1.0, 9.0).finished());
  EXPECT_NEAR(parabola.Evaluate(2.0)(0), 4.0, kRoundOff);
  EXPECT_NEAR(parabola.Derivative(0.5)(0), 1.0, kRoundOff);
}

TEST(CubicSpline, RejectsBadAbscissae) {
  EXPECT_THROW(CubicSpline({0.0}, Eigen::MatrixXd::Zero(1, 1)), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, 0.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace adam
