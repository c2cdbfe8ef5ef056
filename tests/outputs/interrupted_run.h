#pragma once
// A run killed by SIGKILL while it streams a time history, for result_file_test.cc (read back
// with the HDF5 C API) and write_interrupted_result.cc (read back with h5py by
// read_interrupted_h5.py).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "outputs/result_file.h"
#include "tests/outputs/sample_results.h"

namespace adam::sample {

constexpr char kInterruptedHistory[] = "interrupted";

// Writes the provenance and the model, streams `rows` rows of SampleTime, SampleState and
// SampleOutput into /simulations/interrupted, and kills its own process in the middle of the
// run: no destructor and no Commit run, as when SIGKILL comes from outside.
[[noreturn]] inline void StreamThenKill(const std::string& path, long rows,
                                        long flush_interval_rows) {
  const AeroelasticPlant plant = MakePlant();
  ResultFile file(path, plant.units);
  file.WriteProvenance(MakeProvenance());
  file.WriteModel(plant);
  TimeHistorySpec spec = MakeHistorySpec(kInterruptedHistory);
  spec.flush_interval_rows = flush_interval_rows;
  TimeHistoryWriter history = file.StartTimeHistory(spec);
  for (long r = 0; r < rows; ++r) history.Append(SampleTime(r), SampleState(r), SampleOutput(r));
  kill(getpid(), SIGKILL);
  std::abort();  // not reached: SIGKILL cannot be caught
}

// Runs StreamThenKill in a child process and waits for it. Returns an empty string when the
// child died of SIGKILL, otherwise what happened instead.
inline std::string RunInterrupted(const std::string& path, long rows, long flush_interval_rows) {
  std::fflush(nullptr);  // the child must not write the parent's buffered output again
  const pid_t child = fork();
  if (child < 0) return std::string("fork failed: ") + std::strerror(errno);
  if (child == 0) {
    try {
      StreamThenKill(path, rows, flush_interval_rows);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "interrupted run: %s\n", e.what());
    }
    _exit(3);  // no atexit handlers: HDF5's would close the file the test is about
  }
  int status = 0;
  if (waitpid(child, &status, 0) != child) {
    return std::string("waitpid failed: ") + std::strerror(errno);
  }
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) return "";
  if (WIFSIGNALED(status)) return "child died of signal " + std::to_string(WTERMSIG(status));
  return "child exited with status " + std::to_string(WEXITSTATUS(status));
}

}  // namespace adam::sample
