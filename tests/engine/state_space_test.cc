#include "engine/state_space.h"

#include <complex>

#include <gtest/gtest.h>

namespace adam {
namespace {

constexpr double kRoundOff = 1e-12;

using Complex = std::complex<double>;

Eigen::MatrixXcd Resolvent(const Eigen::MatrixXd& a, Complex s) {
  return (s * Eigen::MatrixXcd::Identity(a.rows(), a.cols()) - a.cast<Complex>()).inverse();
}

// A third-order actuator w^3 / (s + w)^3 in controllable form.
StateSpace ThirdOrderActuator(double w) {
  StateSpace s;
  s.A = (Eigen::MatrixXd(3, 3) << 0, 1, 0, 0, 0, 1, -w * w * w, -3 * w * w, -3 * w).finished();
  s.B = (Eigen::MatrixXd(3, 1) << 0, 0, 1).finished();
  s.C = (Eigen::MatrixXd(1, 3) << w * w * w, 0, 0).finished();
  s.D = Eigen::MatrixXd::Zero(1, 1);
  return s;
}

TEST(OutputDerivative, ThirdOrderActuatorGivesRateAndAccelerationFromStatesAndJerkWithFeedThrough) {
  const double w = 20.0;
  const StateSpace actuator = ThirdOrderActuator(w);
  const Complex s(0.5, 3.0);
  const Complex g = std::pow(w, 3) / std::pow(s + w, 3);
  for (int order = 0; order <= 3; ++order) {
    Eigen::RowVectorXd c, d;
    ASSERT_TRUE(OutputDerivative(actuator, 0, order, &c, &d));
    const Complex value =
        (c.cast<Complex>() * Resolvent(actuator.A, s) * actuator.B.cast<Complex>())(0, 0) + d(0);
    EXPECT_NEAR(std::abs(value - std::pow(s, order) * g), 0.0, kRoundOff * std::abs(g) * 1e3);
    EXPECT_EQ(d(0) != 0.0, order == 3);
  }
  Eigen::RowVectorXd c, d;
  EXPECT_FALSE(OutputDerivative(actuator, 0, 4, &c, &d));
}

TEST(EliminateInputDerivatives, KeepsEveryTransferFunctionAndDrivesTheStatesByTheBaseInput) {
  // u = [v; v'; v''] for two base inputs, random matrices.
  std::srand(7);
  StateSpace dut;
  dut.A = Eigen::MatrixXd::Random(5, 5) - 3.0 * Eigen::MatrixXd::Identity(5, 5);
  dut.B = Eigen::MatrixXd::Random(5, 6);
  dut.C = Eigen::MatrixXd::Random(3, 5);
  dut.D = Eigen::MatrixXd::Random(3, 6);
  const StateSpace result = EliminateInputDerivatives(dut, 2);
  EXPECT_EQ(result.B.rightCols(4).cwiseAbs().maxCoeff(), 0.0);
  const Complex s(0.2, 1.3);
  auto transfer = [&s](const StateSpace& g) {
    Eigen::MatrixXcd h = g.C.cast<Complex>() * Resolvent(g.A, s) * g.B.cast<Complex>() +
                         g.D.cast<Complex>();
    return Eigen::MatrixXcd(h.middleCols(0, 2) + s * h.middleCols(2, 2) + s * s * h.middleCols(4, 2));
  };
  EXPECT_LT((transfer(result) - transfer(dut)).norm(), kRoundOff * 1e2 * transfer(dut).norm());
  EXPECT_THROW(EliminateInputDerivatives(dut, 4), std::invalid_argument);
}

TEST(RemoveUnobservedStates, DropsStatesNothingDependsOnAndKeepsTheRest) {
  StateSpace dut;
  // x2 drives only x3, x3 drives nothing and is not measured: both go, in that order.
  dut.A = (Eigen::MatrixXd(3, 3) << -1, 0, 0, 0, -2, 0, 0, 1, -3).finished();
  dut.B = Eigen::MatrixXd::Ones(3, 1);
  dut.C = (Eigen::MatrixXd(1, 3) << 1, 0, 0).finished();
  dut.D = Eigen::MatrixXd::Zero(1, 1);
  dut.state_names = {"kept", "feeds_x3", "unseen"};
  const StateSpace result = RemoveUnobservedStates(dut);
  ASSERT_EQ(result.num_states(), 1);
  EXPECT_EQ(result.state_names, std::vector<std::string>{"kept"});
  EXPECT_EQ(result.A(0, 0), -1.0);
}

TEST(RemoveUnreachableStates, DropsStatesNothingDrivesAndKeepsTheTransferFunction) {
  StateSpace dut;
  // x1 is driven by u, x2 by x1; x3 (an undriven lag) feeds x1 but nothing drives it: it goes,
  // and with it its eigenvalue -3, while y(s) / u(s) is unchanged (x3 stays at rest).
  dut.A = (Eigen::MatrixXd(3, 3) << -1, 0, 5, 2, -2, 0, 0, 0, -3).finished();
  dut.B = (Eigen::MatrixXd(3, 1) << 1, 0, 0).finished();
  dut.C = (Eigen::MatrixXd(1, 3) << 0, 1, 1).finished();
  dut.D = Eigen::MatrixXd::Zero(1, 1);
  dut.state_names = {"driven", "downstream", "at_rest"};
  const StateSpace result = RemoveUnreachableStates(dut);
  ASSERT_EQ(result.num_states(), 2);
  EXPECT_EQ(result.state_names, (std::vector<std::string>{"driven", "downstream"}));
  const std::complex<double> s(0.3, 2.0);
  // y/u = 2 / ((s + 1)(s + 2)) by hand.
  const std::complex<double> expected = 2.0 / ((s + 1.0) * (s + 2.0));
  const Eigen::MatrixXcd resolvent =
      (s * Eigen::MatrixXcd::Identity(2, 2) - result.A.cast<std::complex<double>>()).inverse();
  const std::complex<double> found =
      (result.C.cast<std::complex<double>>() * resolvent * result.B.cast<std::complex<double>>())(0, 0);
  EXPECT_LT(std::abs(found - expected), 1e-14 * std::abs(expected));
}

}  // namespace
}  // namespace adam

namespace adam {
namespace {

TEST(SelectChannels, KeepsTheNamedChannelsInTheGivenOrderAndNamesUnknownOnes) {
  StateSpace dut;
  dut.A = Eigen::MatrixXd::Identity(2, 2);
  dut.B = (Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished();
  dut.C = (Eigen::MatrixXd(2, 2) << 7, 8, 9, 10).finished();
  dut.D = (Eigen::MatrixXd(2, 3) << 11, 12, 13, 14, 15, 16).finished();
  dut.input_names = {"a", "b", "c"};
  dut.output_names = {"y", "z"};
  const StateSpace result = SelectChannels(dut, {"c", "a"}, {"z"});
  EXPECT_EQ(result.B, (Eigen::MatrixXd(2, 2) << 3, 1, 6, 4).finished());
  EXPECT_EQ(result.C, (Eigen::MatrixXd(1, 2) << 9, 10).finished());
  EXPECT_EQ(result.D, (Eigen::MatrixXd(1, 2) << 16, 14).finished());
  EXPECT_EQ(result.input_names, (std::vector<std::string>{"c", "a"}));
  EXPECT_EQ(SelectChannels(dut, {}, {}).D, dut.D);
  try {
    SelectChannels(dut, {"d"}, {});
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "no input 'd'; the inputs are: 'a' 'b' 'c'");
  }
}

}  // namespace
}  // namespace adam
