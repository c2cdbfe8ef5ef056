#pragma once
// An OutputSink that keeps every sample, for the simulation tests.
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "engine/simulator.h"

namespace adam::test_support {

struct Recording : OutputSink {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x, y;

  void Append(double time, const Eigen::VectorXd& state, const Eigen::VectorXd& output) override {
    t.push_back(time);
    x.push_back(state);
    y.push_back(output);
  }

  // Entry i of every sample of `of` (x or y) as one column.
  static Eigen::VectorXd Column(const std::vector<Eigen::VectorXd>& of, Eigen::Index i) {
    Eigen::VectorXd column(static_cast<Eigen::Index>(of.size()));
    for (std::size_t k = 0; k < of.size(); ++k) column[static_cast<Eigen::Index>(k)] = of[k][i];
    return column;
  }
};

}  // namespace adam::test_support
