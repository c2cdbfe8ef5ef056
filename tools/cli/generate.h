#pragma once
#include <string>
#include <vector>

namespace adam::cli {

// adam generate typical-section [options]: writes a deck and its GAF table (see --help);
// adam generate nastran [options]: a deck over a Nastran run's OP4 and f06 files;
// adam generate beam-wing [options]: a modal cantilever wing with flaps and a gust column.
int RunGenerate(const std::vector<std::string>& args);

// The generators' option values: "0.1,0.3,0.8" as numbers (UsageError naming `option` for an
// item that is not a finite number, or for none), and `count` >= 2 equally spaced values.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);
std::vector<double> LinearSweep(double from, double to, int count);

}  // namespace adam::cli
