#include "engine/state_space.h"

#include <sstream>

namespace adam {
namespace {

void CheckShape(const char* name, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() == rows && m.cols() == cols) return;
  std::ostringstream msg;
  msg << "StateSpace: " << name << " is " << m.rows() << "x" << m.cols() << ", expected " << rows
      << "x" << cols;
  throw std::invalid_argument(msg.str());
}

void CheckNames(const char* what, const std::vector<std::string>& names, Eigen::Index expected) {
  if (names.empty() || static_cast<Eigen::Index>(names.size()) == expected) return;
  std::ostringstream msg;
  msg << "StateSpace: " << names.size() << " " << what << " names for " << expected << " "
      << what << "s";
  throw std::invalid_argument(msg.str());
}

}  // namespace

void StateSpace::CheckConsistent() const {
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  CheckShape("A", A, n, n);
  CheckShape("B", B, n, m);
  CheckShape("C", C, p, n);
  CheckShape("D", D, p, m);
  CheckNames("state", state_names, n);
  CheckNames("input", input_names, m);
  CheckNames("output", output_names, p);
}

}  // namespace adam
