#pragma once
// A linear time-invariant system in the paper's Eq. 6-7 form:
//   dx/dt = A x + B u,   y = C x + D u.
// Names label every state, input and output so that results can be written and read by name.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace adam {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> state_names, input_names, output_names;

  int num_states() const { return static_cast<int>(A.rows()); }
  int num_inputs() const { return static_cast<int>(B.cols()); }
  int num_outputs() const { return static_cast<int>(C.rows()); }

  // Throws std::invalid_argument naming the offending matrix and its sizes.
  void CheckConsistent() const;
};

}  // namespace adam
