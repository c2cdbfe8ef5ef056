#include "engine/linear_assignment.h"

#include <limits>
#include <sstream>
#include <stdexcept>

namespace adam {

std::vector<int> SolveLinearAssignment(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  if (n > m || !cost.allFinite()) {
    std::ostringstream msg;
    msg << "SolveLinearAssignment: cost matrix is " << n << "x" << m
        << (n > m ? ", expected no more rows than columns" : " with a non-finite entry");
    throw std::invalid_argument(msg.str());
  }
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // Kuhn-Munkres with row potentials u and column potentials v, 1-based with a sentinel
  // column 0; row_of[j] is the row matched to column j (0 = free).
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> row_of(m + 1, 0), previous_column(m + 1, 0);
  for (int row = 1; row <= n; ++row) {
    row_of[0] = row;
    int column = 0;
    std::vector<double> min_reduced(m + 1, kInfinity);
    std::vector<bool> used(m + 1, false);
    do {
      used[column] = true;
      const int current_row = row_of[column];
      double delta = kInfinity;
      int next_column = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = cost(current_row - 1, j - 1) - u[current_row] - v[j];
        if (reduced < min_reduced[j]) {
          min_reduced[j] = reduced;
          previous_column[j] = column;
        }
        if (min_reduced[j] < delta) {
          delta = min_reduced[j];
          next_column = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          min_reduced[j] -= delta;
        }
      }
      column = next_column;
    } while (row_of[column] != 0);
    // Augment along the alternating path back to the sentinel.
    do {
      const int previous = previous_column[column];
      row_of[column] = row_of[previous];
      column = previous;
    } while (column != 0);
  }
  std::vector<int> column_of(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of[j] != 0) column_of[row_of[j] - 1] = j - 1;
  }
  return column_of;
}

}  // namespace adam
