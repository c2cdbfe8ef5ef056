#pragma once
// The typical sections of BENCHMARKS.md (cases TS-HP and FL-3) with b = 1 m and
// rho = 1.225 kg/m^3, shared by the flutter tests.
#include <vector>

#include "models/typical_section.h"

namespace adam::test_cases {

constexpr double kBenchmarkDensity = 1.225;  // [kg/m^3]

// TS-HP (Hodges & Pierce) and FL-3 (3-DOF with flap), as shipped (models/typical_section.h).
inline TypicalSectionParameters HodgesPierceSection(CirculationModel circulation) {
  TypicalSectionParameters s = adam::HodgesPierceSection();
  s.circulation = circulation;
  return s;
}

inline TypicalSectionParameters FlapSection(CirculationModel circulation) {
  TypicalSectionParameters s = adam::FlapSection();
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
