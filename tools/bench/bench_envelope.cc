// adam envelope on 1 and 2 MPI ranks: an envelope of 100 points (5 Mach x 20 altitudes, two
// fits and p-k at 60 speeds each, and the matched points) of the shipped 3-DOF flap section,
// run by mpirun -np 1 and -np 2 in turn. Each run reports the wall time of its sweep (without
// MPI's start-up); the ratio is the speedup. The two files must agree in every result dataset
// (h5diff), so the speedup is of the same work.
//
//   build/tools/bench_envelope [repetitions]
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

constexpr const char* kEnvelope = R"(analyses:
  envelope:
    mach: {from: 0.3, to: 0.9, count: 5}
    altitudes: {from: 0, to: 15000, count: 20}
    speeds: {from: 50, to: 500, count: 60}
    requirements: {dive: {eas: 250, mach: 0.9}, limit: {eas: 220, mach: 0.85}}
)";

// The shipped deck up to its analyses, then the envelope.
void WriteDeck(const fs::path& dir) {
  const fs::path shipped = fs::path(ADAM_SOURCE_DIR) / "models/flap_3dof";
  fs::copy_file(shipped / "flap_3dof_gaf0.csv", dir / "flap_3dof_gaf0.csv",
                fs::copy_options::overwrite_existing);
  std::ifstream in(shipped / "flap_3dof.yaml");
  std::ofstream out(dir / "envelope.yaml");
  for (std::string line; std::getline(in, line) && line != "analyses:";) out << line << "\n";
  out << kEnvelope;
}

// User and system CPU time of every finished child process so far [s].
double ChildrenCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// The sweep's wall time from the line "envelope: ... in <t> s"; `cpu_s` gets the CPU time of
// the whole run (every rank, with MPI's start-up).
double RunSweep(const fs::path& dir, int ranks, const std::string& file, double* cpu_s) {
  const double cpu_before = ChildrenCpuSeconds();
  const std::string command =
      "cd '" + dir.string() + "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "mpirun --oversubscribe --bind-to none -np " + std::to_string(ranks) + " '" ADAM_BINARY_DIR "/tools/adam' "
      "envelope envelope.yaml -o " + file + " > run.log 2>&1";
  std::system(command.c_str());
  *cpu_s = ChildrenCpuSeconds() - cpu_before;
  std::ifstream log(dir / "run.log");
  std::stringstream text;
  text << log.rdbuf();
  std::smatch match;
  const std::string s = text.str();
  if (!std::regex_search(s, match, std::regex("rank\\(s\\) in ([0-9.e+-]+) s"))) {
    std::cerr << "bench_envelope: no sweep time in the output of -np " << ranks << ":\n" << s;
    std::exit(1);
  }
  return std::stod(match[1]);
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 1;
  const fs::path dir = fs::temp_directory_path() / ("adam_bench_envelope_" + std::to_string(getpid()));
  fs::create_directories(dir);
  WriteDeck(dir);
  double best1 = 1e300, best2 = 1e300, cpu1 = 0.0, cpu2 = 0.0;
  for (int r = 0; r < repetitions; ++r) {
    best1 = std::min(best1, RunSweep(dir, 1, "np1.h5", &cpu1));
    best2 = std::min(best2, RunSweep(dir, 2, "np2.h5", &cpu2));
  }
  int same = 0;
  for (const char* group : {"/envelope/points", "/envelope/flutter", "/envelope/matched_points"}) {
    const std::string diff = "cd '" + dir.string() + "' && h5diff -q np1.h5 np2.h5 " + group;
    same += std::system(diff.c_str()) == 0;
  }
  std::printf("envelope of 100 points (3-DOF flap section, 2 fits + p-k, 60 speeds), sweep wall "
              "time, best of %d:\n  -np 1: %.2f s\n  -np 2: %.2f s\n  speedup: %.2fx "
              "(target >= 1.8)\n  CPU time of the runs (all ranks, with start-up): %.2f s and %.2f s; "
              "wall / CPU of -np 1: %.2f (above 1: the machine is shared)\n"
              "  files agree in every result group: %s\n",
              repetitions, best1, best2, best1 / best2, cpu1, cpu2, best1 / cpu1,
              same == 3 ? "yes" : "NO");
  fs::remove_all(dir);
  return same == 3 ? 0 : 1;
}
