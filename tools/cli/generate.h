#pragma once
#include <vector>

#include "tools/cli/command_line.h"

namespace adam::cli {

// adam generate typical-section [options]: writes a deck and its GAF table (see --help);
// adam generate beam-wing [options]: a modal cantilever wing with flaps and a gust column;
// adam generate nastran [options]: a deck over a Nastran run's OP4 and f06 files.
void AddGenerateCommands(CommandLine& line);

// `count` >= 2 equally spaced values from `from` to `to`, for the generators' sweeps.
std::vector<double> LinearSweep(double from, double to, int count);

}  // namespace adam::cli
