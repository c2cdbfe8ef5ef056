#pragma once
// Shared by the simulation benchmarks: a sink that stores the states as the recursion does, the
// best-of-repetitions timer, their command lines' comma lists and solver names.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/simulator.h"

namespace adam::bench {

// "102,600,2400" -> {"102", "600", "2400"}.
inline std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) items.push_back(item);
  return items;
}

// Stores every state sample in a preallocated matrix, as the recursion does.
struct StateStore : adam::OutputSink {
  Eigen::MatrixXd x;
  Eigen::Index count = 0;
  void Append(double, const Eigen::VectorXd& state, const Eigen::VectorXd&) override {
    x.col(count++) = state;
  }
};

// Wall time and process CPU time, best of the repetitions each. The machine is shared: under
// load the wall time measures the neighbours, the CPU time still measures the method.
struct Timing {
  double wall_s = 1e300, cpu_s = 1e300;
};

template <typename F>
Timing BestOf(int repetitions, F&& run) {
  Timing best;
  for (int r = 0; r < repetitions; ++r) {
    const auto wall_start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    run();
    const double cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    best.wall_s = std::min(best.wall_s, wall);
    best.cpu_s = std::min(best.cpu_s, cpu);
  }
  return best;
}

// "dense", "klu", "modal", "auto"; nullopt for another name.
inline std::optional<adam::LinearSolverKind> ParseSolver(const std::string& name) {
  return adam::LinearSolverKindFromString(name);
}

}  // namespace adam::bench
