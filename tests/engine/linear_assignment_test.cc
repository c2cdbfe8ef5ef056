#include "engine/linear_assignment.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <gtest/gtest.h>

namespace adam {
namespace {

double TotalCost(const Eigen::MatrixXd& cost, const std::vector<int>& column) {
  double total = 0.0;
  for (std::size_t r = 0; r < column.size(); ++r) total += cost(r, column[r]);
  return total;
}

TEST(SolveLinearAssignment, BeatsGreedyOnClassicExample) {
  Eigen::MatrixXd cost(3, 3);
  cost << 4, 1, 3,
          2, 0, 5,
          3, 2, 2;
  // Greedy would give row 1 column 1 (cost 0); the optimum is 1 + 2 + 2 = 5.
  const std::vector<int> dut = SolveLinearAssignment(cost);
  EXPECT_EQ(dut, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(TotalCost(cost, dut), 5.0);
}

TEST(SolveLinearAssignment, MatchesBruteForceOnRandomMatrices) {
  std::srand(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd cost = Eigen::MatrixXd::Random(6, 6).array() + 1.0;
    std::vector<int> permutation(6);
    std::iota(permutation.begin(), permutation.end(), 0);
    double best = std::numeric_limits<double>::infinity();
    do {
      best = std::min(best, TotalCost(cost, permutation));
    } while (std::next_permutation(permutation.begin(), permutation.end()));
    const std::vector<int> dut = SolveLinearAssignment(cost);
    std::vector<int> sorted = dut;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4, 5}));
    EXPECT_NEAR(TotalCost(cost, dut), best, 1e-12);
  }
}

TEST(SolveLinearAssignment, RectangularLeavesWorstColumnFree) {
  Eigen::MatrixXd cost(2, 3);
  cost << 1, 9, 2,
          9, 9, 1;
  EXPECT_EQ(SolveLinearAssignment(cost), (std::vector<int>{0, 2}));
}

TEST(SolveLinearAssignment, RejectsMoreRowsThanColumns) {
  EXPECT_THROW(SolveLinearAssignment(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace adam
