#pragma once
#include <string>
#include <vector>

namespace adam::cli {

// adam generate beam-wing [options] -o DECK.yaml: the Goland cantilever of models/beam_wing.h
// projected on its lowest in-vacuo modes, with trailing-edge flaps, a gust column, a
// rate-feedback law on one flap and the analyses that exercise them (see --help). `args`
// starts with "beam-wing".
int RunGenerateBeamWing(const std::vector<std::string>& args);

}  // namespace adam::cli
