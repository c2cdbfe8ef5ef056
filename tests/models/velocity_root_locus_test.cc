#include "models/velocity_root_locus.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "models/fitting.h"
#include "models/typical_section.h"

namespace adam {
namespace {

// Case TS-HP (BENCHMARKS.md, Hodges & Pierce): b = 1 m, omega_alpha = 100 rad/s.
constexpr double kOmegaAlpha = 100.0;
constexpr double kDensity = 1.225;

TypicalSectionParameters HodgesPierce(CirculationModel circulation) {
  TypicalSectionParameters s;
  s.semichord = 1.0;
  s.mass_ratio = 20.0;
  s.reference_density = kDensity;
  s.a = -0.2;
  s.x_alpha = 0.1;
  s.r_alpha_squared = 0.24;
  s.omega_h = 40.0;
  s.omega_alpha = kOmegaAlpha;
  s.circulation = circulation;
  return s;
}

// The Roger fit of a Jones table with Jones' own lags is exact (the table is of Roger form).
const std::vector<double> kJonesTableK = {0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
                                          0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0};

std::vector<double> Velocities(double first, double last, double step) {
  std::vector<double> v;
  for (double x = first; x <= last + 1e-9; x += step) v.push_back(x);
  return v;
}

const Crossing* FindCrossing(const VelocityRootLocus& locus, Crossing::Kind kind) {
  for (const Crossing& c : locus.crossings) {
    if (c.kind == kind && c.destabilizing) return &c;
  }
  return nullptr;
}

TEST(ComputeVelocityRootLocus, HodgesPierceJonesFlutterAndDivergenceAsPublished) {
  const AeroelasticPlant plant =
      MakeTypicalSection(HodgesPierce(CirculationModel::kJones), kJonesTableK);
  RogerOptions roger;
  roger.lags = {0.0455, 0.3};
  const RogerFit fit = FitRoger(plant.tables[0], roger);
  FlutterOptions options;
  options.density = kDensity;
  options.velocities = Velocities(20.0, 300.0, 10.0);
  const VelocityRootLocus dut = ComputeVelocityRootLocus(plant, fit, options);

  const Crossing* flutter = FindCrossing(dut, Crossing::Kind::kFlutter);
  ASSERT_NE(flutter, nullptr);
  // Hodges & Pierce print 4 digits: 2.1704 and 0.6443 (half a unit in the last digit).
  EXPECT_NEAR(flutter->speed / kOmegaAlpha, 2.1704, 5e-5);
  EXPECT_NEAR(flutter->frequency_rad_s / kOmegaAlpha, 0.6443, 5e-5);
  EXPECT_NEAR(flutter->reduced_frequency, flutter->frequency_rad_s / flutter->speed, 1e-15);
  EXPECT_EQ(flutter->method, "root-locus");
  EXPECT_EQ(flutter->fit_kind, "roger");
  EXPECT_NEAR(flutter->eigenvalue.real(), 0.0, 1e-6);
  // Divergence is a static property, exact for any fit with A0 = Q(0): sqrt(mu r^2/(1 + 2a)).
  const Crossing* divergence = FindCrossing(dut, Crossing::Kind::kDivergence);
  ASSERT_NE(divergence, nullptr);
  EXPECT_NEAR(divergence->speed / kOmegaAlpha, std::sqrt(20.0 * 0.24 / 0.6), 1e-8);
  EXPECT_EQ(divergence->frequency_rad_s, 0.0);
  std::cout << "TS-HP Jones root locus: flutter " << flutter->speed / kOmegaAlpha << " at "
            << flutter->frequency_rad_s / kOmegaAlpha << " on branch '" << flutter->mode
            << "'; divergence " << divergence->speed / kOmegaAlpha << " on '" << divergence->mode
            << "'\n";
  for (const std::string& name : dut.branch_names) std::cout << "  branch " << name << "\n";
}

}  // namespace
}  // namespace adam
