#pragma once
#include "tools/cli/command_line.h"

namespace adam::cli {

// adam generate nastran --op4 F --f06 F ...: a deck that reads a Nastran flutter model where it
// is (the f06's modes, the OP4's QHH), with Nastran's conventions (see --help); a subcommand of
// `generate`.
void AddGenerateNastranCommand(CommandLine& line, CLI::App* generate);

}  // namespace adam::cli
