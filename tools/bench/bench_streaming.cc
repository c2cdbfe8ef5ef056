// Times the streaming time-history writer (outputs/result_file.h) with the periodic flush at
// several intervals against the same writer that never flushes before Finish, in the same
// process, and prints the ratios and the peak memory.
//
//   bench_streaming [rows=1000000] [columns=50] [repetitions=3] [intervals=8192,1024]
//                   [directory=<temp>]
//
// Each run creates a result file, streams `rows` rows of `columns` doubles (40 states and 10
// outputs for the default 50), finishes the history and commits. The rows are smooth signals
// sin(w_j t + phi_j), as a simulation writes, so that deflate compresses them as it would real
// output; they are computed once into a block of kBlockRows rows that the runs cycle through,
// so the timing is the writer's alone. The configurations alternate within each repetition,
// so that a neighbour's load on the shared machine hits them alike; best of the repetitions.
//
// Memory: the peak resident set after a run of rows/10 rows and after all runs; the writer
// holds one chunk of rows, so the two agree whatever `rows` is.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "outputs/result_file.h"
#include "tools/bench/bench_timing.h"

namespace {

constexpr long kBlockRows = 4096;  // distinct rows, 4 chunks: deflate never sees a repeat
constexpr double kOutputStep = 1e-3;
constexpr long kNeverFlush = std::numeric_limits<long>::max();

struct Rows {
  std::vector<Eigen::VectorXd> states, outputs;
};

Rows MakeRows(int columns) {
  const int num_outputs = columns / 5;
  const int num_states = columns - num_outputs;
  Rows rows;
  for (long r = 0; r < kBlockRows; ++r) {
    const double t = r * kOutputStep;
    Eigen::VectorXd row(columns);
    for (int j = 0; j < columns; ++j) row[j] = std::sin((1.0 + 0.37 * j) * t + 0.1 * j);
    rows.states.push_back(row.head(num_states));
    rows.outputs.push_back(row.tail(num_outputs));
  }
  return rows;
}

adam::TimeHistorySpec MakeSpec(const Rows& rows, long flush_interval_rows) {
  adam::TimeHistorySpec spec;
  spec.name = "bench";
  for (Eigen::Index j = 0; j < rows.states[0].size(); ++j) {
    spec.state_names.push_back("x" + std::to_string(j));
    spec.state_units.push_back("1");
  }
  for (Eigen::Index j = 0; j < rows.outputs[0].size(); ++j) {
    spec.output_names.push_back("y" + std::to_string(j));
    spec.output_units.push_back("1");
  }
  spec.flush_interval_rows = flush_interval_rows;
  return spec;
}

void Stream(const std::string& path, const Rows& rows, long count, long flush_interval_rows) {
  adam::ResultFile file(path, adam::UnitSystem{});
  adam::TimeHistoryWriter writer = file.StartTimeHistory(MakeSpec(rows, flush_interval_rows));
  for (long r = 0; r < count; ++r) {
    writer.Append(r * kOutputStep, rows.states[r % kBlockRows], rows.outputs[r % kBlockRows]);
  }
  writer.Finish(adam::SolverStatistics{});
  file.Commit();
}

long PeakResidentKiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

std::vector<long> ParseIntervals(const std::string& text) {
  std::vector<long> intervals;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) intervals.push_back(std::stol(item));
  return intervals;
}

}  // namespace

int main(int argc, char** argv) {
  const long rows = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int columns = argc > 2 ? std::atoi(argv[2]) : 50;
  const int repetitions = argc > 3 ? std::atoi(argv[3]) : 3;
  std::vector<long> intervals = ParseIntervals(argc > 4 ? argv[4] : "8192,1024");
  const std::filesystem::path directory =
      argc > 5 ? std::filesystem::path(argv[5]) : std::filesystem::temp_directory_path();
  const std::string path = (directory / "bench_streaming.h5").string();

  const Rows block = MakeRows(columns);
  Stream(path, block, rows / 10, adam::kDefaultFlushIntervalRows);
  const long resident_short_kib = PeakResidentKiB();

  intervals.insert(intervals.begin(), kNeverFlush);
  std::vector<adam::bench::Timing> best(intervals.size());
  for (int repetition = 0; repetition < repetitions; ++repetition) {
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      const adam::bench::Timing t =
          adam::bench::BestOf(1, [&] { Stream(path, block, rows, intervals[i]); });
      best[i].wall_s = std::min(best[i].wall_s, t.wall_s);
      best[i].cpu_s = std::min(best[i].cpu_s, t.cpu_s);
    }
  }
  const std::uintmax_t file_bytes = std::filesystem::file_size(path);
  std::filesystem::remove(path);

  std::printf("%ld rows x %d columns, %.0f MB raw, %.0f MB on disk, best of %d\n", rows, columns,
              rows * (columns + 1) * 8e-6, file_bytes * 1e-6, repetitions);
  std::printf("%-22s %9s %9s %11s %11s %12s\n", "flush interval [rows]", "wall [s]", "cpu [s]",
              "wall ratio", "cpu ratio", "flushes");
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const bool never = intervals[i] == kNeverFlush;
    std::printf("%-22s %9.3f %9.3f %11.4f %11.4f %12ld\n",
                never ? "never (Finish only)" : std::to_string(intervals[i]).c_str(),
                best[i].wall_s, best[i].cpu_s, best[i].wall_s / best[0].wall_s,
                best[i].cpu_s / best[0].cpu_s, never ? 0 : rows / intervals[i]);
  }
  std::printf("peak resident set: %ld KiB after %ld rows, %ld KiB after %ld rows\n",
              resident_short_kib, rows / 10, PeakResidentKiB(), rows);
  return 0;
}
