#pragma once
#include "tools/cli/command_line.h"

namespace adam::cli {

// adam generate beam-wing [options] -o DECK.yaml: the Goland cantilever of models/beam_wing.h
// projected on its lowest in-vacuo modes, with trailing-edge flaps, a gust column, a
// rate-feedback law on one flap and the analyses that exercise them (see --help); a subcommand
// of `generate`.
void AddGenerateBeamWingCommand(CommandLine& line, CLI::App* generate);

}  // namespace adam::cli
