#include "models/in_vacuo_modes.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "engine/errors.h"

namespace adam {
namespace {

constexpr double kRoundOff = 1e-12;

ModalStructure TwoMassChain() {
  // Two unit masses, springs of 1 to ground and 1 between: omega^2 = 1 and 3, shapes (1, 1) and
  // (1, -1) / sqrt(2) at unit generalized mass.
  ModalStructure s;
  s.coordinates = {"x1", "x2"};
  s.mass = Eigen::Matrix2d::Identity();
  s.stiffness = (Eigen::Matrix2d() << 2.0, -1.0, -1.0, 2.0).finished();
  return s;
}

TEST(ComputeInVacuoModes, ChainFrequenciesShapesAndNames) {
  const InVacuoModes dut = ComputeInVacuoModes(TwoMassChain(), UnitSystem{});
  EXPECT_NEAR(dut.frequencies_rad_s(0), 1.0, kRoundOff);
  EXPECT_NEAR(dut.frequencies_rad_s(1), std::sqrt(3.0), kRoundOff);
  EXPECT_NEAR(std::abs(dut.shapes(0, 0)), 1.0 / std::sqrt(2.0), kRoundOff);
  EXPECT_NEAR(dut.shapes(0, 0), dut.shapes(1, 0), kRoundOff);
  EXPECT_NEAR(dut.shapes(0, 1), -dut.shapes(1, 1), kRoundOff);
  // 1 rad/s = 0.159 Hz; the in-phase mode's largest entry is a tie won by the first coordinate.
  EXPECT_EQ(dut.names[0], "mode 1 (x1, 0.159 Hz)");
  EXPECT_EQ(dut.names[1], "mode 2 (x1, 0.276 Hz)");
}

TEST(ComputeInVacuoModes, DiagonalStructureIsNamedByCoordinates) {
  ModalStructure s;
  s.coordinates = {"torsion", "bending"};
  s.mass = Eigen::Matrix2d::Identity();
  s.stiffness = Eigen::Vector2d(400.0, 25.0).asDiagonal();
  const InVacuoModes dut = ComputeInVacuoModes(s, UnitSystem{});
  EXPECT_EQ(dut.names, (std::vector<std::string>{"bending", "torsion"}));  // ascending frequency
}

TEST(ComputeInVacuoModes, FrequencyUnitFollowsTheDeck) {
  ModalStructure s = TwoMassChain();
  UnitSystem units;
  units.time = "min";
  EXPECT_EQ(ComputeInVacuoModes(s, units).names[0], "mode 1 (x1, 0.159 cycles/min)");
}

TEST(InVacuoModes, DominantModeByKineticAndStrainMeasure) {
  const InVacuoModes dut = ComputeInVacuoModes(TwoMassChain(), UnitSystem{});
  const Eigen::VectorXcd mostly_second =
      (0.3 * dut.shapes.col(0) + 1.0 * dut.shapes.col(1)).cast<std::complex<double>>();
  EXPECT_EQ(dut.DominantMode(mostly_second), 1);
  // Amplitudes 1 and 0.7: kinetic picks mode 1, strain weights by omega (1 vs 1.73) and picks 2.
  const Eigen::VectorXcd close =
      (1.0 * dut.shapes.col(0) + 0.7 * dut.shapes.col(1)).cast<std::complex<double>>();
  EXPECT_EQ(dut.DominantMode(close, InVacuoModes::Measure::kKinetic), 0);
  EXPECT_EQ(dut.DominantMode(close, InVacuoModes::Measure::kStrain), 1);
}

TEST(ComputeInVacuoModes, RejectsBadMatrices) {
  ModalStructure s = TwoMassChain();
  s.stiffness = Eigen::Matrix3d::Identity();
  EXPECT_THROW(ComputeInVacuoModes(s, UnitSystem{}), std::invalid_argument);
  s = TwoMassChain();
  s.mass(1, 1) = -1.0;
  try {
    ComputeInVacuoModes(s, UnitSystem{});
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_STREQ(e.what(), "in-vacuo modes: mass matrix is not positive definite: smallest "
                           "eigenvalue -1 (largest 1)");
  }
}

}  // namespace
}  // namespace adam
