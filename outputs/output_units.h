#pragma once
// Units that outputs/ derives from the deck's UnitSystem, shared by the HDF5 file and the
// summaries so that both label a quantity identically.
#include <string>

#include "models/aeroelastic_plant.h"

namespace adam {

inline constexpr double kTwoPi = 6.283185307179586476925286766559;

// Cycles per time unit: "Hz" for seconds.
inline std::string FrequencyHzUnit(const UnitSystem& units) {
  return units.time == "s" ? "Hz" : "1/" + units.time;
}

// Unit of a Laplace-domain eigenvalue s.
inline std::string EigenvalueUnit(const UnitSystem& units) { return "1/" + units.time; }

}  // namespace adam
