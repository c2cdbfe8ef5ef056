#pragma once
// The unit systems a deck may name (docs/input-format.md, "units"). adam never converts: the
// deck states its consistent system once and every number is in it; the names only label
// results and guard against an inconsistent set (force must equal mass * length / time^2).
#include <string>
#include <vector>

#include "models/aeroelastic_plant.h"
#include "models/standard_atmosphere.h"

namespace adam {

// SI, ft-slug-s, in-lbf-s and mm-t-s, as UnitSystems named so.
const std::vector<UnitSystem>& NamedUnitSystems();

// The unit names known for "length", "mass", "time" or "force".
std::vector<std::string> KnownUnits(const std::string& quantity);

// Empty when force = mass * length / time^2 holds (to 1e-6), else a sentence with both sides
// in newtons. Throws std::invalid_argument for a unit not in KnownUnits.
std::string DescribeInconsistentUnits(const UnitSystem& units);

// The SI size of the system's length, mass and time units (for the standard atmosphere).
// Throws std::invalid_argument for a unit not in KnownUnits.
SiScales SiScalesOf(const UnitSystem& units);

}  // namespace adam
