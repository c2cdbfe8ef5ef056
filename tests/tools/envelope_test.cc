// adam envelope end to end: the same file from one MPI rank and from two, and a sweep killed
// mid-way and resumed giving the file of an uninterrupted run.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "tests/scratch_directory.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

const std::string kAdam = std::string(ADAM_BINARY_DIR) + "/tools/adam";

// The shipped Hodges & Pierce section with its table at Mach 0 and 0.6 (the same Q: the test is
// of the sweep, not of the aerodynamics), `machs` x `altitudes` points.
void WriteDeck(const fs::path& path, const std::string& machs, int altitudes, bool pk) {
  const std::string csv =
      std::string(ADAM_SOURCE_DIR) + "/models/hodges_pierce/hodges_pierce_gaf0.csv";
  const std::string k = "[0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1, 1.2, "
                        "1.5, 2, 2.5, 3]";
  std::ofstream deck(path);
  deck << "adam_deck: 1\nunits: SI\nstructure:\n  coordinates: [\"h/b\", \"alpha\"]\n"
       << "  mass: [[76.96902001294994, 7.696902001294994], [7.696902001294994, 18.472564803107986]]\n"
       << "  stiffness: [[123150.4320207199, 0], [0, 184725.64803107985]]\n"
       << "aerodynamics:\n  semichord: 1\n  reference_area: 1\n  tables:\n"
       << "    - {mach: 0, reduced_frequencies: " << k << ", Q: {csv: \"" << csv << "\"}}\n"
       << "    - {mach: 0.6, reduced_frequencies: " << k << ", Q: {csv: \"" << csv << "\"}}\n"
       << "fits:\n  - {name: roger, kind: roger, mach: 0, lags: [0.1, 0.3, 0.8]}\n"
       << "analyses:\n  envelope:\n    mach: " << machs << "\n"
       << "    altitudes: {from: 0, to: 12000, count: " << altitudes << "}\n"
       << "    speeds: {from: 60, to: 400, count: 30}\n    pk: " << (pk ? "true" : "false") << "\n"
       << "    requirements: {dive: {eas: 200, mach: 0.9}, limit: {eas: 180, mach: 0.85}}\n";
}

int Shell(const std::string& command, const fs::path& dir) {
  const std::string line = "cd '" + dir.string() + "' && " + command + " > run.log 2>&1";
  const int status = std::system(line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Log(const fs::path& dir) {
  std::ifstream in(dir / "run.log");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// h5diff's verdict on the groups that hold results (everything but /envelope/timing and the
// provenance, whose command line and creation time differ by design).
int DiffResults(const fs::path& dir, const std::string& a, const std::string& b) {
  for (const char* group : {"/model", "/envelope/points", "/envelope/flutter",
                            "/envelope/matched_points", "/envelope/speeds"}) {
    const int code = Shell("h5diff -q " + a + " " + b + " " + group, dir);
    if (code != 0) return code;
  }
  return 0;
}

std::vector<double> ReadDoubles(const std::string& path, const char* dataset) {
  std::vector<double> values;
  H5E_auto2_t saved;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &saved, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);   // a file being written may not open yet
  // HDF5 locks a file open for writing; the test reads it anyway, as of the writer's last
  // flush (the environment's HDF5_USE_FILE_LOCKING is read once, when HDF5 starts).
  const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_file_locking(access, false, true);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access);
  H5Pclose(access);
  if (file >= 0) {
    const hid_t set = H5Dopen2(file, dataset, H5P_DEFAULT);
    if (set >= 0) {
      const hid_t space = H5Dget_space(set);
      values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
      if (H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
        values.clear();
      }
      H5Sclose(space);
      H5Dclose(set);
    }
    H5Fclose(file);
  }
  H5Eset_auto2(H5E_DEFAULT, saved, data);
  return values;
}

int Count(const std::vector<double>& flags) {
  int n = 0;
  for (double f : flags) n += f != 0.0;
  return n;
}

class EnvelopeCommand : public testing::ScratchDirectoryTest {};

TEST_F(EnvelopeCommand, TwoMpiRanksWriteTheFileOfOne) {
  if (std::system("command -v mpirun > /dev/null") != 0) GTEST_SKIP() << "no mpirun";
  WriteDeck(dir_ / "env.yaml", "[0.5, 0.9]", 3, true);
  ASSERT_NE(Shell("'" + kAdam + "' envelope env.yaml -o one.h5", dir_), 2) << Log(dir_);
  // As root (CI, this machine) OpenMPI refuses to start without these; 2 ranks on 2 cores.
  // LeakSanitizer (the sanitized build) would report OpenMPI's own allocations at exit.
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                             "ASAN_OPTIONS=detect_leaks=0 mpirun --oversubscribe -np 2 ";
  ASSERT_NE(Shell(mpirun + "'" + kAdam + "' envelope env.yaml -o two.h5", dir_), 2) << Log(dir_);
  EXPECT_EQ(Count(ReadDoubles((dir_ / "two.h5").string(), "/envelope/points/complete")), 6);
  EXPECT_EQ(DiffResults(dir_, "one.h5", "two.h5"), 0) << Log(dir_);
}

TEST_F(EnvelopeCommand, ResumeAfterAKillGivesTheUninterruptedFile) {
  WriteDeck(dir_ / "env.yaml", "[0.5, 0.7, 0.9]", 6, false);
  ASSERT_NE(Shell("'" + kAdam + "' envelope env.yaml -o whole.h5", dir_), 2) << Log(dir_);
  const std::string killed = (dir_ / "killed.h5").string();
  const pid_t child = fork();
  if (child == 0) {
    if (chdir(dir_.c_str()) != 0) _exit(126);
    execl(kAdam.c_str(), "adam", "envelope", "env.yaml", "-o", "killed.h5",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // SIGKILL once a few points are on disk: no code of adam runs after it.
  int complete = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (complete < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    complete = Count(ReadDoubles(killed, "/envelope/points/complete"));
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  const std::vector<double> flags = ReadDoubles(killed, "/envelope/points/complete");
  const int kept = Count(flags);
  ASSERT_GE(kept, 3);
  ASSERT_LT(kept, 18) << "the sweep ended before the kill; nothing left to resume";
  const std::vector<double> seconds = ReadDoubles(killed, "/envelope/timing/seconds");

  ASSERT_NE(Shell("'" + kAdam + "' envelope env.yaml -o killed.h5 --resume", dir_), 2) << Log(dir_);
  EXPECT_NE(Log(dir_).find("resuming: " + std::to_string(kept) + " of 18 points kept"),
            std::string::npos) << Log(dir_);
  EXPECT_EQ(DiffResults(dir_, "whole.h5", "killed.h5"), 0);
  // The kept points were not computed again: their timings are those of the killed run.
  const std::vector<double> resumed = ReadDoubles(killed, "/envelope/timing/seconds");
  for (std::size_t i = 0; i < flags.size(); ++i) {
    if (flags[i] != 0.0) {
      EXPECT_EQ(resumed[i], seconds[i]) << "point " << i;
    }
  }
}

}  // namespace
}  // namespace adam
