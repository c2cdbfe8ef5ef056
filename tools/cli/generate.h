#pragma once
#include <string>
#include <vector>

namespace adam::cli {

// adam generate typical-section [options]: writes a deck and its GAF table (see --help).
int RunGenerate(const std::vector<std::string>& args);

}  // namespace adam::cli
