#pragma once
#include "tools/cli/command_line.h"

namespace adam::cli {

// adam generate typical-section [options]: writes a deck and its GAF table (see --help);
// adam generate nastran [options]: a deck over a Nastran run's OP4 and f06 files.
void AddGenerateCommands(CommandLine& line);

}  // namespace adam::cli
