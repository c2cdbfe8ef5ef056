#pragma once
// The typical sections of BENCHMARKS.md (cases TS-HP and FL-3) with b = 1 m and
// rho = 1.225 kg/m^3, shared by the flutter tests.
#include <vector>

#include "models/typical_section.h"

namespace adam::test_cases {

constexpr double kBenchmarkDensity = 1.225;  // [kg/m^3]

// TS-HP (Hodges & Pierce): a = -1/5, x_alpha = 1/10, mu = 20, r_alpha^2 = 6/25,
// omega_h / omega_alpha = 2/5 with omega_alpha = 100 rad/s.
inline TypicalSectionParameters HodgesPierceSection(CirculationModel circulation) {
  TypicalSectionParameters s;
  s.semichord = 1.0;
  s.mass_ratio = 20.0;
  s.reference_density = kBenchmarkDensity;
  s.a = -0.2;
  s.x_alpha = 0.1;
  s.r_alpha_squared = 0.24;
  s.omega_h = 40.0;
  s.omega_alpha = 100.0;
  s.circulation = circulation;
  return s;
}

// FL-3: 3-DOF section with a trailing-edge flap.
inline TypicalSectionParameters FlapSection(CirculationModel circulation) {
  TypicalSectionParameters s;
  s.with_flap = true;
  s.semichord = 1.0;
  s.mass_ratio = 40.0;
  s.reference_density = kBenchmarkDensity;
  s.a = -0.4;
  s.c = 0.6;
  s.x_alpha = 0.2;
  s.x_beta = 0.0125;
  s.r_alpha_squared = 0.25;
  s.r_beta_squared = 0.00625;
  s.omega_h = 50.0;
  s.omega_alpha = 100.0;
  s.omega_beta = 300.0;
  s.circulation = circulation;
  return s;
}

// The reduced frequencies BENCHMARKS.md tabulates for its fit cross-checks.
inline std::vector<double> BenchmarkFitFrequencies() {
  return {0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
          0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0};
}

inline std::vector<double> Velocities(double first, double last, double step) {
  std::vector<double> v;
  for (int i = 0; first + i * step <= last + 1e-9 * step; ++i) v.push_back(first + i * step);
  return v;
}

}  // namespace adam::test_cases
