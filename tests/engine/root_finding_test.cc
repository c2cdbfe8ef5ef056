#include "engine/root_finding.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "engine/errors.h"

namespace adam {
namespace {

constexpr double kTolerance = 1e-12;

TEST(FindBracketedRoot, SolvesDottieNumberToTolerance) {
  auto f = [](double x) { return std::cos(x) - x; };
  const BracketedRoot dut = FindBracketedRoot(f, 0.0, 1.0, f(0.0), f(1.0), kTolerance);
  EXPECT_NEAR(dut.x, 0.739085133215160642, 2 * kTolerance);
  EXPECT_LE(dut.evaluations, 10);  // Illinois is superlinear here (bisection would need 40)
}

TEST(FindBracketedRoot, HighlyCurvedFunctionStillConvergesNoSlowerThanBisection) {
  // Plain regula falsi keeps the right end forever here and crawls.
  auto f = [](double x) { return std::pow(x, 15) - 0.1; };
  const BracketedRoot dut = FindBracketedRoot(f, 0.0, 1.5, f(0.0), f(1.5), kTolerance);
  EXPECT_NEAR(dut.x, std::pow(0.1, 1.0 / 15.0), 2 * kTolerance);
  // Bisection needs log2(1.5 / 1e-12) = 41 halvings; the safeguard adds at most one regula
  // falsi step per bisection.
  EXPECT_LE(dut.evaluations, 2 * 41 + 2);
}

TEST(FindBracketedRoot, ReturnsExactEndpointRoot) {
  auto f = [](double x) { return x - 2.0; };
  EXPECT_EQ(FindBracketedRoot(f, 2.0, 3.0, 0.0, 1.0, kTolerance).x, 2.0);
}

TEST(FindBracketedRoot, RejectsMissingSignChange) {
  auto f = [](double x) { return x * x + 1.0; };
  EXPECT_THROW(FindBracketedRoot(f, -1.0, 1.0, 2.0, 2.0, kTolerance), std::invalid_argument);
}

TEST(FindBracketedRoot, ReportsExhaustedBudget) {
  auto f = [](double x) { return x * x * x - 0.3; };
  EXPECT_THROW(FindBracketedRoot(f, 0.0, 1.0, f(0.0), f(1.0), 1e-300, 3), NumericalError);
}

}  // namespace
}  // namespace adam
