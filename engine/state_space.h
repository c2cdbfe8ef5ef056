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

// y_i^(order) = c x + d u exactly, when the output's first order-1 derivatives need no
// derivative of u (its Markov parameters D, C B, ..., C A^(order-2) B vanish in row i). The
// paper's actuators (D_a = 0) give the plant its control-surface rates and accelerations this
// way. Returns false, and leaves c and d untouched, when the output's relative degree is too
// low.
bool OutputDerivative(const StateSpace& system, int output, int order, Eigen::RowVectorXd* c,
                      Eigen::RowVectorXd* d);

// For a system whose inputs are stacked by derivative order, u = [v; v'; ...; v^(r)] with
// num_base columns each, an equivalent realisation whose state equation is driven by v alone:
// repeatedly z = x - B_j v^(j-1) from the highest order down, which moves the derivative terms
// into the output equation (D). Inputs, outputs and their names are unchanged; the states are
// shifted by input terms (identical when the inputs are zero). A derivative column of the
// result's D that is zero is not needed by any output.
StateSpace EliminateInputDerivatives(const StateSpace& system, int num_base);

// The same system with only the named inputs and outputs, in the order given (an empty list
// keeps all). Throws std::invalid_argument naming an unknown channel and listing the known ones.
StateSpace SelectChannels(const StateSpace& system, const std::vector<std::string>& inputs,
                          const std::vector<std::string>& outputs);

// Drops states that no output and no other state depends on (zero column in C and zero
// off-diagonal column in A, repeatedly): e.g. aerodynamic lag states of a control input whose
// aerodynamic columns are zero. Exact: only structural zeros count.
StateSpace RemoveUnobservedStates(const StateSpace& system);

// The dual: drops states that no input and no other state drives (zero row in B and zero
// off-diagonal row in A, repeatedly), e.g. the lag states of a control input that is never
// driven once its columns of B are zeroed. Their response from rest is zero, so the outputs are
// unchanged; their eigenvalues (the diagonal entries) leave the spectrum. Exact: only
// structural zeros count.
StateSpace RemoveUnreachableStates(const StateSpace& system);

}  // namespace adam
