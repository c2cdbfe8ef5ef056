#pragma once
// The linear assignment problem: match n rows to n of m >= n columns at minimum total cost.
#include <vector>

#include <Eigen/Dense>

namespace adam {

// Returns column[row] minimising sum_row cost(row, column[row]) exactly (Hungarian method with
// potentials, O(n^2 m)). Throws std::invalid_argument if cost has more rows than columns or a
// non-finite entry.
std::vector<int> SolveLinearAssignment(const Eigen::MatrixXd& cost);

}  // namespace adam
