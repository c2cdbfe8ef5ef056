#include "engine/state_space.h"

#include <algorithm>
#include <functional>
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

namespace adam {
namespace {

// A Markov parameter counts as zero when it is round-off relative to the product it comes from.
bool NegligibleRow(const Eigen::RowVectorXd& value, double scale) {
  return value.cwiseAbs().maxCoeff() <= 1e-12 * scale;
}

}  // namespace

bool OutputDerivative(const StateSpace& system, int output, int order, Eigen::RowVectorXd* c,
                      Eigen::RowVectorXd* d) {
  Eigen::RowVectorXd c_k = system.C.row(output);
  Eigen::RowVectorXd d_k = system.D.row(output);
  const double b_norm = system.B.norm();
  for (int k = 0; k < order; ++k) {
    // y^(k+1) = c_k A x + c_k B u + d_k u': needs d_k = 0.
    if (system.num_inputs() > 0 && !NegligibleRow(d_k, std::max(1.0, c_k.norm() * b_norm))) {
      return false;
    }
    d_k = c_k * system.B;
    c_k = c_k * system.A;
  }
  if (system.num_inputs() > 0 && d_k.size() > 0 &&
      NegligibleRow(d_k, c_k.norm() * b_norm + 1e-300)) {
    d_k.setZero();
  }
  *c = c_k;
  *d = d_k;
  return true;
}

StateSpace EliminateInputDerivatives(const StateSpace& system, int num_base) {
  system.CheckConsistent();
  if (num_base <= 0 || system.num_inputs() % num_base != 0) {
    std::ostringstream msg;
    msg << "EliminateInputDerivatives: " << system.num_inputs()
        << " inputs are not whole derivative groups of " << num_base;
    throw std::invalid_argument(msg.str());
  }
  StateSpace result = system;
  const int m = num_base;
  for (int j = system.num_inputs() / m - 1; j >= 1; --j) {
    const Eigen::MatrixXd b_j = result.B.middleCols(j * m, m);
    result.B.middleCols((j - 1) * m, m) += result.A * b_j;
    result.D.middleCols((j - 1) * m, m) += result.C * b_j;
    result.B.middleCols(j * m, m).setZero();
  }
  return result;
}

namespace {

std::vector<int> ChannelIndices(const std::vector<std::string>& wanted,
                                const std::vector<std::string>& names, const char* what) {
  std::vector<int> indices;
  if (wanted.empty()) {
    for (std::size_t i = 0; i < names.size(); ++i) indices.push_back(static_cast<int>(i));
    return indices;
  }
  for (const std::string& name : wanted) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::ostringstream msg;
      msg << "no " << what << " '" << name << "'; the " << what << "s are:";
      for (const std::string& n : names) msg << " '" << n << "'";
      throw std::invalid_argument(msg.str());
    }
    indices.push_back(static_cast<int>(it - names.begin()));
  }
  return indices;
}

}  // namespace

StateSpace SelectChannels(const StateSpace& system, const std::vector<std::string>& inputs,
                          const std::vector<std::string>& outputs) {
  const std::vector<int> in = ChannelIndices(inputs, system.input_names, "input");
  const std::vector<int> out = ChannelIndices(outputs, system.output_names, "output");
  StateSpace result;
  result.A = system.A;
  result.B = system.B(Eigen::all, in);
  result.C = system.C(out, Eigen::all);
  result.D = system.D(out, in);
  result.state_names = system.state_names;
  for (int i : in) result.input_names.push_back(system.input_names[i]);
  for (int i : out) result.output_names.push_back(system.output_names[i]);
  return result;
}

namespace {

// The system restricted to the states `kept`, in order.
StateSpace KeepStates(const StateSpace& system, const std::vector<int>& kept) {
  StateSpace result;
  result.A = system.A(kept, kept);
  result.B = system.B(kept, Eigen::all);
  result.C = system.C(Eigen::all, kept);
  result.D = system.D;
  for (int i : kept) {
    if (!system.state_names.empty()) result.state_names.push_back(system.state_names[i]);
  }
  result.input_names = system.input_names;
  result.output_names = system.output_names;
  return result;
}

// The states left after removing, repeatedly, every state j for which coupled(j, kept) is false.
std::vector<int> KeepCoupled(int n, const std::function<bool(int, const std::vector<int>&)>& coupled) {
  std::vector<int> kept(n);
  for (int i = 0; i < n; ++i) kept[i] = i;
  for (bool removed = true; removed;) {
    removed = false;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (coupled(kept[k], kept)) continue;
      kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(k));
      removed = true;
      break;
    }
  }
  return kept;
}

}  // namespace

StateSpace RemoveUnobservedStates(const StateSpace& system) {
  system.CheckConsistent();
  return KeepStates(system, KeepCoupled(system.num_states(), [&system](int j, const std::vector<int>& kept) {
    if (system.C.rows() > 0 && system.C.col(j).cwiseAbs().maxCoeff() > 0.0) return true;
    for (int i : kept) {
      if (i != j && system.A(i, j) != 0.0) return true;
    }
    return false;
  }));
}

StateSpace RemoveUnreachableStates(const StateSpace& system) {
  system.CheckConsistent();
  return KeepStates(system, KeepCoupled(system.num_states(), [&system](int i, const std::vector<int>& kept) {
    if (system.B.cols() > 0 && system.B.row(i).cwiseAbs().maxCoeff() > 0.0) return true;
    for (int j : kept) {
      if (j != i && system.A(i, j) != 0.0) return true;
    }
    return false;
  }));
}

}  // namespace adam
