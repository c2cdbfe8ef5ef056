// Writes the sample result file of sample_results.h and its JSON crossing table, for
// read_h5.py to check with h5py and Python's json module.
// Usage: outputs_write_sample_result <file.h5> <file.json>
#include <exception>
#include <fstream>
#include <iostream>

#include "outputs/summary.h"
#include "tests/outputs/sample_results.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " <file.h5> <file.json>\n";
    return 2;
  }
  try {
    // Three full chunks and a partial one, so h5py reads across chunk boundaries.
    constexpr long kHistoryRows = 3 * 1024 + 5;
    adam::sample::WriteSampleFile(argv[1], kHistoryRows);
    std::ofstream json(argv[2]);
    json << adam::FormatCrossingsJson(adam::sample::MakeCrossings(), adam::UnitSystem{});
    if (!json) throw std::runtime_error(std::string("cannot write ") + argv[2]);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
