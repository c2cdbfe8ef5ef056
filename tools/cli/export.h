#pragma once
#include <string>

#include "tools/cli/command_line.h"

namespace adam::cli {

// adam export DECK --fit F --velocity V [--density RHO] -o FILE.h5|FILE.mat (see --help).
// `command_line` is recorded as the HDF5 file's provenance; it must outlive the parse.
void AddExportCommand(CommandLine& line, const std::string& command_line);

}  // namespace adam::cli
