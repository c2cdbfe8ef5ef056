#pragma once
// An LTI system closed through piecewise-linear elements (actuator position and rate limits,
// deadband, hinge freeplay), simulated with CVODE's root finding (engine/simulator.h):
//   dx/dt = A x + B u + Bn n,   y = C x + D u + Dn n,   z = Cz x + Dz u,   n_i = f_i(z_i)
// (z: element inputs, n: element outputs; z has no feedthrough from n, so there is no
// algebraic loop).
//
// Every element is one continuous three-piece linear function v = p(w) of one signal w with
// breakpoints lo < hi (PiecewiseLinear):
//  - static elements (saturation, deadband, freeplay): w = z_i, n_i = v;
//  - a rate limit is the same function with a state: its output n_i = r obeys
//      dr/dt = clamp(K (z_i - r), -R, R),
//    i.e. w = K (z_i - r) and dr/dt = v with p the saturation at -R, R (a first-order actuator
//    of bandwidth K whose rate saturates). The simulation state is X = [x; r] (one r per rate
//    limit, in element order).
// A regime fixes each element's piece (below lo, between, above hi), so v = s w + o and the
// closed system is affine:
//   dX/dt = A_r X + B_r u + f_r,   [y; n] = C_r X + D_r u + e_r,
// built per regime on first entry and cached with its linear-solver set-up by the Simulator
// (regime key: base-3 digits, one per element). Root functions: w_i - lo_i and w_i - hi_i.
// After a root (and after every periodic instant, and at t_start) each element's piece is
// decided from the sign of w - breakpoint; a w exactly on a breakpoint takes the side it
// crossed to, or (no crossing) the side dw/dt points to under the current regime with u held,
// or keeps its piece.
//
// Sliding: the elements are continuous, so the right-hand side is continuous across every
// breakpoint and no trajectory is trapped on one (no Filippov sliding mode); one that stays on
// a breakpoint (a constant input exactly at a limit) is the same in both adjacent regimes,
// and CVODE masks a root function that stays zero until it moves away. Chattering roots are
// still guarded by the Simulator (NumericalError after kMaxChatteringRoots).
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "engine/simulator.h"
#include "engine/state_space.h"

namespace adam {

// v = p(w): continuous, linear on (-inf, lo], [lo, hi], [hi, inf).
struct PiecewiseLinear {
  double lower_breakpoint = -1.0, upper_breakpoint = 1.0;
  double slope_below = 0.0, slope_between = 1.0, slope_above = 0.0;
  double value_at_lower = -1.0;  // p(lo)

  double value_at_upper() const;
  double operator()(double w) const;
};

struct NonlinearElement {
  std::string name;
  PiecewiseLinear shape;
  // 0: static, n = shape(z). > 0: a rate limit of this bandwidth K (shape a saturation at -R, R).
  double rate_bandwidth_per_s = 0.0;

  bool is_rate_limit() const { return rate_bandwidth_per_s > 0.0; }
};

// Position limit: n = clamp(z, lower, upper). Throws std::invalid_argument unless lower < upper.
NonlinearElement Saturation(std::string name, double lower, double upper);
// n = 0 for |z| <= half_width, slope (z -/+ half_width) outside. half_width > 0.
NonlinearElement Deadband(std::string name, double half_width, double slope = 1.0);
// Hinge freeplay: a spring of this stiffness with a gap of +-gap, the force
// stiffness (z - gap sign z) outside the gap, 0 inside: a deadband with slope = stiffness.
NonlinearElement Freeplay(std::string name, double gap, double stiffness);
// Actuator rate limit: dn/dt = clamp(K (z - n), -max_rate, max_rate), K = bandwidth_per_s.
NonlinearElement RateLimit(std::string name, double max_rate, double bandwidth_per_s);

struct NonlinearSystem {
  StateSpace linear;       // A, B, C, D with the names of x, u, y
  Eigen::MatrixXd Bn, Dn;  // states x elements, outputs x elements
  Eigen::MatrixXd Cz, Dz;  // elements x states, elements x inputs
  std::vector<NonlinearElement> elements;

  int num_elements() const { return static_cast<int>(elements.size()); }
  int num_rate_limits() const;
  // The simulation state X = [x; r].
  int num_states() const { return linear.num_states() + num_rate_limits(); }
  // Throws std::invalid_argument naming the matrix and its sizes, or the element and its
  // parameters.
  void CheckConsistent() const;
};

// An element on the signals of an existing LTI system: it reads the output named `input` (its
// z) and drives the input named `output` (its n), e.g. a rate limit between a control law's
// command output and the actuator's command input of a loop broken at that signal.
struct ElementPlacement {
  NonlinearElement element;
  std::string input;   // an output of the system
  std::string output;  // an input of the system
};

// The system closed through the elements: u = the inputs not driven by an element (in order),
// y = all outputs (z rows included). Throws std::invalid_argument for an unknown signal (listing
// the known ones), an input driven twice, or an element input that depends directly (D) on an
// element output (an algebraic loop).
NonlinearSystem PlaceElements(const StateSpace& system,
                              const std::vector<ElementPlacement>& placements);

// One change of an element's piece.
struct ElementSwitch {
  double t_s = 0.0;
  int element = 0;
  int piece = 0;  // -1 below lo, 0 between, +1 above hi
};

struct NonlinearStatistics {
  SolverStatistics solver;              // root_events, periodic_instants, regimes included
  std::vector<ElementSwitch> switches;  // in time order (t_start's initial pieces excluded)
  std::vector<int> initial_pieces;      // per element, at t_start
};

// The limit of the number of elements (the regime key's base-3 digits fit a long).
inline constexpr int kMaxNonlinearElements = 39;

class NonlinearSimulator {
 public:
  // Validates the system (CheckConsistent, at most kMaxNonlinearElements elements, at least one
  // state in X) and the options as the Simulator does.
  NonlinearSimulator(NonlinearSystem system, SimulationOptions options);
  ~NonlinearSimulator();
  NonlinearSimulator(NonlinearSimulator&&) noexcept;
  NonlinearSimulator& operator=(NonlinearSimulator&&) noexcept;

  // A digital update at its instants, as in Simulator; it sees and may change X = [x; r].
  void AddPeriodicEvent(PeriodicEvent event);

  // The sink receives X = [x; r] and [y; n]. x0 is X at t_start (std::invalid_argument if its
  // size is not num_states()). A null input means u = 0. Errors as Simulator::Run.
  NonlinearStatistics Run(const Eigen::VectorXd& x0, const InputFunction& input, OutputSink& sink);

  const NonlinearSystem& system() const;

  // [y; n] at X and u (the elements evaluated on their shapes, as in any regime): what a
  // periodic event's update needs to read the outputs, e.g. a digital part sampling y(t_k-).
  Eigen::VectorXd Outputs(const Eigen::VectorXd& X, const Eigen::VectorXd& u) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adam
