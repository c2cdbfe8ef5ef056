#pragma once
// The adam subcommands. Each returns the process exit code (0 success, 1 analysis failure) and
// throws UsageError, InputError or NumericalError, which main() maps to exit codes.
#include <string>
#include <vector>

namespace adam::cli {

int Dispatch(const std::vector<std::string>& args);

}  // namespace adam::cli
