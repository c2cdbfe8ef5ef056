// Streams a time history into a result file and is killed by SIGKILL after <rows> rows
// (interrupted_run.h: the run happens in a child process, which kills itself), so that
// read_interrupted_h5.py can check with h5py what an interrupted run leaves.
// Usage: outputs_write_interrupted_result <file.h5> <rows> <flush_interval_rows>
// Exits 0 when the child died of SIGKILL as planned.
#include <iostream>
#include <string>

#include "tests/outputs/interrupted_run.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " <file.h5> <rows> <flush_interval_rows>\n";
    return 2;
  }
  const std::string failure = adam::sample::RunInterrupted(argv[1], std::stol(argv[2]),
                                                           std::stol(argv[3]));
  if (!failure.empty()) {
    std::cerr << "the run was to die of SIGKILL, but " << failure << "\n";
    return 1;
  }
  return 0;
}
