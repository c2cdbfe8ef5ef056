#pragma once
// Time-domain simulation of dx/dt = A x + B u(t), y = C x + D u with SUNDIALS CVODE (BDF,
// Newton). This header is the shared contract; the step order is documented in the class
// comment of Simulator (simulator.cc implements it).
#include <functional>
#include <string>

#include <Eigen/Dense>

#include "engine/state_space.h"

namespace adam {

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

// Throws NumericalError with the time, the CVODE flag name and advice on failure.
SolverStatistics SimulateLti(const StateSpace& system, const Eigen::VectorXd& x0,
                             const InputFunction& input, const SimulationOptions& options,
                             OutputSink& sink);

}  // namespace adam
