#pragma once
// A state space as a MATLAB .mat file (level 5, which MATLAB and Octave's `load` read), written
// by libmatio: A, B, C, D, the state, input and output names and units as cell arrays of char,
// and fit, velocity, density with their units.
#include <string>

#include "engine/state_space.h"
#include "models/aeroelastic_plant.h"
#include "outputs/result_file.h"

namespace adam {

// Throws OutputError when the file cannot be written (it is then removed).
void WriteStateSpaceMat(const std::string& path, const StateSpaceInfo& info,
                        const StateSpace& system, const UnitSystem& units);

}  // namespace adam
