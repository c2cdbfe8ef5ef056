#pragma once
// Time-domain simulation of dx/dt = A x + B u(t), y = C x + D u with SUNDIALS CVODE (BDF,
// Newton). This header is the shared contract; the step order is documented in the class
// comment of Simulator (simulator.cc implements it).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/state_space.h"

namespace adam {

// kModal: A = V Lambda V^-1 once, then (I - gamma A) x = b costs two real n x n products for any
// gamma (no refactorisation when CVODE changes its step). kKlu: sparse LU (SuiteSparse).
// kAuto: modal if A is diagonalisable with cond(V) <= kMaxModalCondition, else KLU if A is
// sparse (density < 10 % and n > 200), else dense.
enum class LinearSolverKind { kAuto, kDense, kKlu, kModal };

struct SimulationOptions {
  double t_start = 0.0;
  double t_final = 1.0;
  double output_step = 1e-3;    // outputs come from CVODE's interpolant, not forced steps
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 10'000'000;
  LinearSolverKind linear_solver = LinearSolverKind::kAuto;
};

// Cumulative CVODE counters (summed across re-initialisations).
// jac_evals: CVODE's Jacobian evaluations (dense, KLU: the constant A is copied once per
// (re)initialisation); for the modal solver the one eigendecomposition. linear_setups:
// factorisations of I - gamma A (dense, KLU) or O(n) refreshes of 1/(1 - gamma lambda) (modal).
struct SolverStatistics {
  long steps = 0, rhs_evals = 0, jac_evals = 0, linear_setups = 0, error_test_failures = 0;
  long nonlinear_iterations = 0, nonlinear_convergence_failures = 0;
  std::string linear_solver;   // the solver actually used
};

// Receives every output sample in time order; outputs/ implements one that streams to HDF5.
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void Append(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& y) = 0;
};

using InputFunction = std::function<Eigen::VectorXd(double t)>;

// A discrete update at the sample instants t_k = offset_s + k * period_s (integer k >= 0, never
// accumulated), e.g. a digital controller whose zero-order-held output the InputFunction reads.
// update(t_k, x) sees the continuous state x(t_k-) and may change it in place to x(t_k+).
struct PeriodicEvent {
  double offset_s = 0.0;
  double period_s = 0.0;
  std::function<void(double t, Eigen::VectorXd& x)> update;
};

// Above this condition number of the eigenvector matrix the modal solver is refused (its
// solves would lose more than 8 of 16 digits) and the dense solver is used instead.
inline constexpr double kMaxModalCondition = 1e8;

// Owns CVODE for one LTI system. Step contract of Run (t_j = t_start + j * output_step and
// t_k = offset + k * T are computed from integers, never accumulated):
//
//   t = t_start; apply events due at t; emit(t)
//   loop
//     t_stop = min(next event instant, t_final); CVodeSetStopTime(t_stop)   // 6.4.1 clears it
//     for each output instant t_j in (t, t_stop]:                          // once reached
//       CVode(t_j, CV_NORMAL)   -> CVODE steps past t_j and interpolates; no forced tiny steps
//       emit(t_j)               -> sink.Append(t_j, x, C x + D u(t_j))
//     if t_stop == t_final: stop
//     at t_k = t_stop: x- = CVODE state; for each event due at t_k: update(t_k, x) -> x+
//       CVodeReInit(t_k, x+); CVodeSetInitStep(last step size); statistics accumulated first
//       an output instant equal to t_k shows the post-update values
//
// Root-finding events (saturation, freeplay) slot in at the CVode call: a CV_ROOT_RETURN is
// handled like a sample instant at t_root (discrete update, reinit). Failures throw
// NumericalError "CVODE failed at t = ... s: CV_... (CVODE's message); advice: ...".
class Simulator {
 public:
  // Validates the options (std::invalid_argument naming the field) and chooses the linear
  // solver; the modal decomposition, when tried, is done here once.
  Simulator(StateSpace system, SimulationOptions options);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  void AddPeriodicEvent(PeriodicEvent event);

  // The solver Run will use, after kAuto resolution and any fallback, with the reason,
  // e.g. "dense (modal refused: cond(V) = 3.1e+12 > 1e+08)".
  const std::string& linear_solver_description() const;
  LinearSolverKind linear_solver() const;

  // A null input means u = 0. Throws NumericalError on a CVODE failure; an exception thrown by
  // input, an event update or the sink propagates unchanged.
  SolverStatistics Run(const Eigen::VectorXd& x0, const InputFunction& input,
                       OutputSink& sink);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws NumericalError with the time, the CVODE flag name and advice on failure.
SolverStatistics SimulateLti(const StateSpace& system, const Eigen::VectorXd& x0,
                             const InputFunction& input, const SimulationOptions& options,
                             OutputSink& sink);

}  // namespace adam
