#include "engine/errors.h"
#include "engine/nonlinear_simulation.h"

#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace adam {
namespace {

std::string Sizes(const Eigen::MatrixXd& m) { return ToText(m.rows()) + "x" + ToText(m.cols()); }

void CheckSize(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols,
               const std::string& name, const std::string& meaning) {
  RequireArgument(m.rows() == rows && m.cols() == cols, "NonlinearSystem: " + name + " is " +
                                                           Sizes(m) + ", expected " + ToText(rows) +
                                                           "x" + ToText(cols) + " (" + meaning + ")");
}

// Pieces are -1 (below lo), 0 (between), +1 (above hi); in the regime key's base-3 digits
// between is 0, so that regime 0 has every element between its breakpoints.
long DigitOf(int piece) { return piece == 0 ? 0 : (piece < 0 ? 1 : 2); }
int PieceOfDigit(long digit) { return digit == 0 ? 0 : (digit == 1 ? -1 : 1); }

long KeyOf(const std::vector<int>& pieces) {
  long key = 0;
  for (auto p = pieces.rbegin(); p != pieces.rend(); ++p) key = 3 * key + DigitOf(*p);
  return key;
}

std::vector<int> PiecesOf(long key, int num_elements) {
  std::vector<int> pieces(static_cast<std::size_t>(num_elements));
  for (int& piece : pieces) {
    piece = PieceOfDigit(key % 3);
    key /= 3;
  }
  return pieces;
}

// v = slope w + offset on a piece.
struct Linearisation {
  double slope = 0.0, offset = 0.0;
};

Linearisation OnPiece(const PiecewiseLinear& p, int piece) {
  if (piece < 0) return {p.slope_below, p.value_at_lower - p.slope_below * p.lower_breakpoint};
  if (piece > 0) return {p.slope_above, p.value_at_upper() - p.slope_above * p.upper_breakpoint};
  return {p.slope_between, p.value_at_lower - p.slope_between * p.lower_breakpoint};
}

// The system with the elements' piecewise-linear outputs v as inputs (header: X = [x; r]):
//   dX/dt = A X + B u + Bv v,   [y; n] = C X + D u + Dv v,   w = Cw X + Dw u.
struct ElementLoop {
  Eigen::MatrixXd A, B, Bv, C, D, Dv, Cw, Dw;
  std::vector<PiecewiseLinear> shapes;
  std::vector<std::string> state_names, input_names, output_names;
};

ElementLoop BuildElementLoop(const NonlinearSystem& s) {
  const StateSpace& g = s.linear;
  const Eigen::Index nx = g.num_states(), nu = g.num_inputs(), ny = g.num_outputs();
  const Eigen::Index ne = s.num_elements(), nr = s.num_rate_limits(), n = nx + nr;
  ElementLoop loop;
  loop.A = Eigen::MatrixXd::Zero(n, n);
  loop.A.topLeftCorner(nx, nx) = g.A;
  loop.B = Eigen::MatrixXd::Zero(n, nu);
  loop.B.topRows(nx) = g.B;
  loop.Bv = Eigen::MatrixXd::Zero(n, ne);
  loop.C = Eigen::MatrixXd::Zero(ny + ne, n);
  loop.C.topLeftCorner(ny, nx) = g.C;
  loop.D = Eigen::MatrixXd::Zero(ny + ne, nu);
  loop.D.topRows(ny) = g.D;
  loop.Dv = Eigen::MatrixXd::Zero(ny + ne, ne);
  loop.Cw = Eigen::MatrixXd::Zero(ne, n);
  loop.Dw = Eigen::MatrixXd::Zero(ne, nu);
  loop.state_names = g.state_names;
  loop.input_names = g.input_names;
  loop.output_names = g.output_names;
  Eigen::Index r = nx;  // the next rate-limit state
  for (Eigen::Index i = 0; i < ne; ++i) {
    const NonlinearElement& e = s.elements[static_cast<std::size_t>(i)];
    loop.shapes.push_back(e.shape);
    if (!loop.output_names.empty()) loop.output_names.push_back(e.name);
    if (e.is_rate_limit()) {
      // n_i = r drives the plant; v = dr/dt; w = K (z_i - r).
      loop.A.col(r).head(nx) = s.Bn.col(i);
      loop.C.col(r).head(ny) = s.Dn.col(i);
      loop.C(ny + i, r) = 1.0;
      loop.Bv(r, i) = 1.0;
      loop.Cw.row(i).head(nx) = e.rate_bandwidth_per_s * s.Cz.row(i);
      loop.Cw(i, r) = -e.rate_bandwidth_per_s;
      loop.Dw.row(i) = e.rate_bandwidth_per_s * s.Dz.row(i);
      if (!loop.state_names.empty()) loop.state_names.push_back(e.name);
      ++r;
    } else {
      loop.Bv.col(i).head(nx) = s.Bn.col(i);
      loop.Dv.col(i).head(ny) = s.Dn.col(i);
      loop.Dv(ny + i, i) = 1.0;
      loop.Cw.row(i).head(nx) = s.Cz.row(i);
      loop.Dw.row(i) = s.Dz.row(i);
    }
  }
  return loop;
}

AffineSystem RegimeSystem(const ElementLoop& loop, const std::vector<int>& pieces) {
  const Eigen::Index ne = loop.Cw.rows();
  Eigen::VectorXd slope(ne), offset(ne);
  for (Eigen::Index i = 0; i < ne; ++i) {
    const Linearisation l =
        OnPiece(loop.shapes[static_cast<std::size_t>(i)], pieces[static_cast<std::size_t>(i)]);
    slope[i] = l.slope;
    offset[i] = l.offset;
  }
  const Eigen::MatrixXd bv_s = loop.Bv * slope.asDiagonal();
  const Eigen::MatrixXd dv_s = loop.Dv * slope.asDiagonal();
  AffineSystem regime;
  regime.system.A = loop.A + bv_s * loop.Cw;
  regime.system.B = loop.B + bv_s * loop.Dw;
  regime.system.C = loop.C + dv_s * loop.Cw;
  regime.system.D = loop.D + dv_s * loop.Dw;
  regime.system.state_names = loop.state_names;
  regime.system.input_names = loop.input_names;
  regime.system.output_names = loop.output_names;
  regime.state_offset = loop.Bv * offset;
  regime.output_offset = loop.Dv * offset;
  return regime;
}

// The piece of w; on a breakpoint exactly, the side of the crossing, else of dw/dt (evaluated
// only then), else the current piece if it touches that breakpoint.
template <typename Rate>
int PieceOf(const PiecewiseLinear& p, double w, int crossed_lower, int crossed_upper, int current,
            const Rate& rate) {
  if (w < p.lower_breakpoint) return -1;
  if (w > p.upper_breakpoint) return 1;
  if (w > p.lower_breakpoint && w < p.upper_breakpoint) return 0;
  const bool at_lower = w == p.lower_breakpoint;
  int direction = at_lower ? crossed_lower : crossed_upper;
  if (direction == 0) {
    const double dw = rate();
    direction = dw > 0.0 ? 1 : (dw < 0.0 ? -1 : 0);
  }
  if (direction == 0) return (at_lower ? current <= 0 : current >= 0) ? current : 0;
  if (at_lower) return direction > 0 ? 0 : -1;
  return direction > 0 ? 1 : 0;
}

}  // namespace

double PiecewiseLinear::value_at_upper() const {
  return value_at_lower + slope_between * (upper_breakpoint - lower_breakpoint);
}

double PiecewiseLinear::operator()(double w) const {
  if (w < lower_breakpoint) return value_at_lower + slope_below * (w - lower_breakpoint);
  if (w > upper_breakpoint) return value_at_upper() + slope_above * (w - upper_breakpoint);
  return value_at_lower + slope_between * (w - lower_breakpoint);
}

NonlinearElement Saturation(std::string name, double lower, double upper) {
  RequireArgument(std::isfinite(lower) && std::isfinite(upper) && lower < upper,
                 "Saturation '" + name + "': lower must be < upper; found lower = " + ToText(lower) +
                     ", upper = " + ToText(upper));
  return {std::move(name), {lower, upper, 0.0, 1.0, 0.0, lower}, 0.0};
}

NonlinearElement Deadband(std::string name, double half_width, double slope) {
  RequireArgument(std::isfinite(half_width) && half_width > 0.0 && std::isfinite(slope),
                 "Deadband '" + name + "': half_width must be > 0 and slope finite; found " +
                     "half_width = " + ToText(half_width) + ", slope = " + ToText(slope));
  return {std::move(name), {-half_width, half_width, slope, 0.0, slope, 0.0}, 0.0};
}

NonlinearElement Freeplay(std::string name, double gap, double stiffness) {
  // Checked here too, so that the message uses the freeplay's own words.
  RequireArgument(std::isfinite(gap) && gap > 0.0 && std::isfinite(stiffness),
                 "Freeplay '" + name + "': gap must be > 0 and stiffness finite; found gap = " +
                     ToText(gap) + ", stiffness = " + ToText(stiffness));
  return Deadband(std::move(name), gap, stiffness);
}

NonlinearElement RateLimit(std::string name, double max_rate, double bandwidth_per_s) {
  RequireArgument(std::isfinite(max_rate) && max_rate > 0.0 && std::isfinite(bandwidth_per_s) &&
                     bandwidth_per_s > 0.0,
                 "RateLimit '" + name + "': max_rate and bandwidth_per_s must be > 0; found " +
                     "max_rate = " + ToText(max_rate) + ", bandwidth_per_s = " + ToText(bandwidth_per_s));
  NonlinearElement element = Saturation(std::move(name), -max_rate, max_rate);
  element.rate_bandwidth_per_s = bandwidth_per_s;
  return element;
}

int NonlinearSystem::num_rate_limits() const {
  int count = 0;
  for (const NonlinearElement& e : elements) count += e.is_rate_limit() ? 1 : 0;
  return count;
}

void NonlinearSystem::CheckConsistent() const {
  linear.CheckConsistent();
  const Eigen::Index nx = linear.num_states(), nu = linear.num_inputs(), ny = linear.num_outputs(),
                     ne = num_elements();
  CheckSize(Bn, nx, ne, "Bn", "states x elements");
  CheckSize(Dn, ny, ne, "Dn", "outputs x elements");
  CheckSize(Cz, ne, nx, "Cz", "elements x states");
  CheckSize(Dz, ne, nu, "Dz", "elements x inputs");
  for (const NonlinearElement& e : elements) {
    const PiecewiseLinear& p = e.shape;
    RequireArgument(std::isfinite(p.lower_breakpoint) && std::isfinite(p.upper_breakpoint) &&
                       p.lower_breakpoint < p.upper_breakpoint,
                   "NonlinearSystem: element '" + e.name +
                       "' breakpoints must be finite with lower < upper; found " +
                       ToText(p.lower_breakpoint) + ", " + ToText(p.upper_breakpoint));
    RequireArgument(std::isfinite(p.slope_below) && std::isfinite(p.slope_between) &&
                       std::isfinite(p.slope_above) && std::isfinite(p.value_at_lower) &&
                       std::isfinite(e.rate_bandwidth_per_s) && e.rate_bandwidth_per_s >= 0.0,
                   "NonlinearSystem: element '" + e.name +
                       "' has a non-finite slope or value, or a negative rate bandwidth");
  }
}

namespace {

Eigen::Index IndexOf(const std::vector<std::string>& names, const std::string& name,
                     const std::string& what) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Eigen::Index>(i);
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("PlaceElements: " + what + " '" + name + "' is not one of the " +
                              "system's; known: " + (known.empty() ? "(none named)" : known));
}

}  // namespace

NonlinearSystem PlaceElements(const StateSpace& system,
                              const std::vector<ElementPlacement>& placements) {
  system.CheckConsistent();
  const Eigen::Index ne = static_cast<Eigen::Index>(placements.size());
  std::vector<Eigen::Index> z_rows, n_columns;
  std::vector<bool> driven(static_cast<std::size_t>(system.num_inputs()), false);
  for (const ElementPlacement& p : placements) {
    const std::string element = "element '" + p.element.name + "'";
    z_rows.push_back(IndexOf(system.output_names, p.input, element + " input (an output)"));
    const Eigen::Index column =
        IndexOf(system.input_names, p.output, element + " output (an input)");
    RequireArgument(!driven[static_cast<std::size_t>(column)],
                   "PlaceElements: input '" + p.output + "' is driven by two elements");
    driven[static_cast<std::size_t>(column)] = true;
    n_columns.push_back(column);
  }
  std::vector<Eigen::Index> u_columns;
  for (Eigen::Index j = 0; j < system.num_inputs(); ++j)
    if (!driven[static_cast<std::size_t>(j)]) u_columns.push_back(j);

  NonlinearSystem result;
  StateSpace& lin = result.linear;
  lin.A = system.A;
  lin.B = system.B(Eigen::all, u_columns);
  lin.C = system.C;
  lin.D = system.D(Eigen::all, u_columns);
  lin.state_names = system.state_names;
  lin.output_names = system.output_names;
  for (const Eigen::Index j : u_columns) lin.input_names.push_back(system.input_names[j]);
  result.Bn = system.B(Eigen::all, n_columns);
  result.Dn = system.D(Eigen::all, n_columns);
  result.Cz = system.C(z_rows, Eigen::all);
  result.Dz = system.D(z_rows, u_columns);
  for (Eigen::Index i = 0; i < ne; ++i) {
    const ElementPlacement& p = placements[static_cast<std::size_t>(i)];
    RequireArgument(system.D(z_rows[i], n_columns).isZero(0.0),
                   "PlaceElements: element '" + p.element.name + "' input '" + p.input +
                       "' depends directly (D) on an element output: an algebraic loop; "
                       "put a state (e.g. an actuator lag) between them");
    result.elements.push_back(p.element);
  }
  return result;
}

// ---- NonlinearSimulator -----------------------------------------------------------------------

struct NonlinearSimulator::Impl {
  NonlinearSystem system;
  ElementLoop loop;
  std::optional<Simulator> simulator;
  // Per run:
  const InputFunction* input = nullptr;
  NonlinearStatistics* stats = nullptr;
  std::vector<int> pieces;
  bool started = false;

  Eigen::VectorXd Input(double t) const;
  Eigen::VectorXd ElementInputs(double t, const Eigen::VectorXd& X) const {
    return loop.Cw * X + loop.Dw * Input(t);
  }
  RootEvent MakeRootEvent();
  long Update(double t, const Eigen::VectorXd& X, const std::vector<int>& crossed);
};

Eigen::VectorXd NonlinearSimulator::Impl::Input(double t) const {
  const Eigen::Index m = loop.B.cols();
  if (!*input) return Eigen::VectorXd::Zero(m);
  Eigen::VectorXd u = (*input)(t);
  RequireArgument(u.size() == m, "NonlinearSimulator: input function returned " + ToText(u.size()) +
                                    " values at t = " + ToText(t) + " s, expected " + ToText(m) +
                                    " (the system's inputs)");
  return u;
}

long NonlinearSimulator::Impl::Update(double t, const Eigen::VectorXd& X,
                                      const std::vector<int>& crossed) {
  const Eigen::VectorXd u = Input(t);
  const Eigen::VectorXd w = loop.Cw * X + loop.Dw * u;
  // dw/dt under the current pieces with u held, for a w exactly on a breakpoint.
  const std::vector<int> before = pieces;
  const auto rate = [&](Eigen::Index i) {
    const AffineSystem current = RegimeSystem(loop, before);
    const Eigen::VectorXd dX = current.system.A * X + current.system.B * u + current.state_offset;
    return loop.Cw.row(i).dot(dX);
  };
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int piece = PieceOf(loop.shapes[k], w[i], crossed[2 * k], crossed[2 * k + 1], pieces[k],
                              [&] { return rate(i); });
    if (started && piece != pieces[k]) stats->switches.push_back({t, static_cast<int>(i), piece});
    pieces[k] = piece;
  }
  if (!started) stats->initial_pieces = pieces;
  started = true;
  return KeyOf(pieces);
}

RootEvent NonlinearSimulator::Impl::MakeRootEvent() {
  RootEvent roots;
  for (std::size_t i = 0; i < system.elements.size(); ++i) {
    const NonlinearElement& e = system.elements[i];
    const std::string what = e.is_rate_limit() ? "rate" : "input";
    roots.names.push_back(e.name + " " + what + " at lower breakpoint " +
                          ToText(e.shape.lower_breakpoint));
    roots.names.push_back(e.name + " " + what + " at upper breakpoint " +
                          ToText(e.shape.upper_breakpoint));
  }
  roots.functions = [this](double t, const Eigen::VectorXd& X, Eigen::VectorXd& g) {
    const Eigen::VectorXd w = ElementInputs(t, X);
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const PiecewiseLinear& p = loop.shapes[static_cast<std::size_t>(i)];
      g[2 * i] = w[i] - p.lower_breakpoint;
      g[2 * i + 1] = w[i] - p.upper_breakpoint;
    }
  };
  roots.update = [this](double t, Eigen::VectorXd& X, const std::vector<int>& crossed, long) {
    return Update(t, X, crossed);
  };
  roots.regime_system = [this](long key) {
    return RegimeSystem(loop, PiecesOf(key, system.num_elements()));
  };
  return roots;
}

NonlinearSimulator::NonlinearSimulator(NonlinearSystem system, SimulationOptions options)
    : impl_(std::make_unique<Impl>()) {
  system.CheckConsistent();
  RequireArgument(system.num_elements() <= kMaxNonlinearElements,
                 "NonlinearSimulator: " + ToText(system.num_elements()) + " elements, at most " +
                     ToText(kMaxNonlinearElements));
  RequireArgument(system.num_states() > 0,
                 "NonlinearSimulator: no states (neither the linear part nor a rate limit)");
  impl_->system = std::move(system);
  impl_->loop = BuildElementLoop(impl_->system);
  impl_->pieces.assign(static_cast<std::size_t>(impl_->system.num_elements()), 0);
  // The Simulator's own system is regime 0 (every element between its breakpoints).
  impl_->simulator.emplace(RegimeSystem(impl_->loop, impl_->pieces).system, options);
  if (impl_->system.num_elements() > 0) impl_->simulator->SetRootEvent(impl_->MakeRootEvent());
}

NonlinearSimulator::~NonlinearSimulator() = default;
NonlinearSimulator::NonlinearSimulator(NonlinearSimulator&&) noexcept = default;
NonlinearSimulator& NonlinearSimulator::operator=(NonlinearSimulator&&) noexcept = default;

void NonlinearSimulator::AddPeriodicEvent(PeriodicEvent event) {
  impl_->simulator->AddPeriodicEvent(std::move(event));
}

const NonlinearSystem& NonlinearSimulator::system() const { return impl_->system; }

Eigen::VectorXd NonlinearSimulator::Outputs(const Eigen::VectorXd& X,
                                            const Eigen::VectorXd& u) const {
  const ElementLoop& loop = impl_->loop;
  Eigen::VectorXd v = loop.Cw * X + loop.Dw * u;
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = loop.shapes[static_cast<std::size_t>(i)](v[i]);
  return loop.C * X + loop.D * u + loop.Dv * v;
}

NonlinearStatistics NonlinearSimulator::Run(const Eigen::VectorXd& x0, const InputFunction& input,
                                            OutputSink& sink) {
  RequireArgument(x0.size() == impl_->system.num_states(),
                 "NonlinearSimulator: x0 has " + ToText(x0.size()) + " entries, expected " +
                     ToText(impl_->system.num_states()) + " (" +
                     ToText(impl_->system.linear.num_states()) + " states and " +
                     ToText(impl_->system.num_rate_limits()) + " rate-limit states)");
  NonlinearStatistics stats;
  impl_->input = &input;
  impl_->stats = &stats;
  impl_->started = false;
  impl_->pieces.assign(impl_->pieces.size(), 0);
  stats.solver = impl_->simulator->Run(x0, input, sink);
  return stats;
}

}  // namespace adam
