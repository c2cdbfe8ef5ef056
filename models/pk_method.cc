#include "models/pk_method.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/cubic_spline.h"
#include "engine/eigen_analysis.h"
#include "engine/errors.h"
#include "engine/root_finding.h"
#include "models/in_vacuo_modes.h"
#include "models/velocity_root_locus.h"

namespace adam {
namespace {

using Matrix = Eigen::MatrixXd;

// Below this k, Q_I(k)/k is replaced by its limit dQ_I/dk: Q_I(k) is O(k) and its spline value
// carries an absolute error ~ eps |Q|, so the quotient would lose digits as k -> 0.
constexpr double kSmallReducedFrequency = 1e-6;
// The fixed point k = b Im(s) / V is converged when k moves less than this, relative; flutter
// speeds are refined to 1e-9, so the inner iteration must be much tighter.
constexpr double kIterationTolerance = 1e-12;
constexpr int kMaxIterations = 200;
// k may leave the table by round-off only.
constexpr double kTableSlack = 1e-9;

// Q_R(k) and Q_I(k) of the structural columns from splines of the table.
class InterpolatedAero {
 public:
  InterpolatedAero(const AeroTable& table, int n_s)
      : n_s_(n_s), spline_(table.reduced_frequencies, Flatten(table, n_s)) {}

  double k_min() const { return spline_.x_min(); }
  double k_max() const { return spline_.x_max(); }
  bool Covers(double k) const {
    const double slack = kTableSlack * std::max(1.0, k_max());
    return k >= k_min() - slack && k <= k_max() + slack;
  }
  Matrix Real(double k) const { return Unflatten(spline_.Evaluate(k), 0); }
  // Q_I(k) / k, continued by dQ_I/dk towards k = 0.
  Matrix ImaginaryOverK(double k) const {
    if (k < kSmallReducedFrequency) return Unflatten(spline_.Derivative(k), n_s_ * n_s_);
    return Unflatten(spline_.Evaluate(k), n_s_ * n_s_) / k;
  }

 private:
  static Matrix Flatten(const AeroTable& table, int n_s) {
    Matrix values(table.num_frequencies(), 2 * n_s * n_s);
    for (int i = 0; i < table.num_frequencies(); ++i) {
      const Eigen::MatrixXcd q = table.matrices[i].leftCols(n_s);
      const Matrix re = q.real(), im = q.imag();
      values.row(i) << Eigen::Map<const Eigen::RowVectorXd>(re.data(), n_s * n_s),
          Eigen::Map<const Eigen::RowVectorXd>(im.data(), n_s * n_s);
    }
    return values;
  }
  Matrix Unflatten(const Eigen::RowVectorXd& row, int offset) const {
    return Eigen::Map<const Matrix>(row.data() + offset, n_s_, n_s_);
  }

  int n_s_;
  CubicSpline spline_;
};

struct PkPoint {
  std::complex<double> s;
  Eigen::VectorXcd shape;  // q-part of the eigenvector, unit norm
};

class PkSolver {
 public:
  PkSolver(const AeroelasticPlant& plant, const AeroTable& table, double density,
           const InVacuoModes& modes)
      : structure_(plant.structure),
        reference_(plant.reference),
        density_(density),
        modes_(modes),
        aero_(table, plant.structure.num_structural()),
        mass_lu_(plant.structure.mass),
        damping_(plant.structure.TotalDamping()) {}

  // Iterates mode `mode` at this velocity from the starting point to the p-k fixed point.
  PkPoint Solve(int mode, double velocity, const PkPoint& start) const {
    PkPoint point = start;
    double k = ReducedFrequency(point.s, velocity);
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      CheckCovered(mode, velocity, k);
      point = NearestRoot(SystemMatrix(velocity, k), point);
      const double k_new = ReducedFrequency(point.s, velocity);
      if (std::abs(k_new - k) <= kIterationTolerance * std::max(k, k_new)) return point;
      k = k_new;
    }
    std::ostringstream msg;
    msg << "p-k iteration for " << modes_.names[mode] << " did not converge at V = " << velocity
        << " after " << kMaxIterations << " iterations (k = " << k << ")";
    throw NumericalError(msg.str());
  }

  double ReducedFrequency(std::complex<double> s, double velocity) const {
    return reference_.semichord * std::abs(s.imag()) / velocity;
  }

  const InterpolatedAero& aero() const { return aero_; }

 private:
  void CheckCovered(int mode, double velocity, double k) const {
    if (aero_.Covers(k)) return;
    std::ostringstream msg;
    msg << "p-k: " << modes_.names[mode] << " at V = " << velocity << " needs Q at k = " << k
        << ", outside the table's k range [" << aero_.k_min() << ", " << aero_.k_max() << "]";
    throw NumericalError(msg.str());
  }

  // First-order form of M s^2 + C_eff s + K_eff with the aerodynamics frozen at k.
  Matrix SystemMatrix(double velocity, double k) const {
    const int n = structure_.num_structural();
    const double qa = 0.5 * density_ * velocity * velocity * reference_.reference_area;
    const Matrix stiffness = structure_.stiffness - qa * aero_.Real(k);
    const Matrix damping =
        damping_ - qa * (reference_.semichord / velocity) * aero_.ImaginaryOverK(k);
    Matrix a = Matrix::Zero(2 * n, 2 * n);
    a.topRightCorner(n, n).setIdentity();
    a.bottomLeftCorner(n, n) = -mass_lu_.solve(stiffness);
    a.bottomRightCorner(n, n) = -mass_lu_.solve(damping);
    return a;
  }

  // The root with Im(s) >= 0 that best continues `previous`.
  PkPoint NearestRoot(const Matrix& a, const PkPoint& previous) const {
    const int n = structure_.num_structural();
    const EigenDecomposition d = ComputeEigenDecomposition(a);
    const double scale =
        std::abs(previous.s) + 1e-8 * d.values.cwiseAbs().maxCoeff() + 1e-300;
    PkPoint best;
    double best_cost = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < d.values.size(); ++j) {
      if (d.values(j).imag() < 0.0) continue;
      const Eigen::VectorXcd shape = d.vectors.col(j).head(n).normalized();
      const double mac = std::norm(shape.dot(previous.shape));
      const double cost = std::abs(d.values(j) - previous.s) / scale + (1.0 - mac);
      if (cost < best_cost) {
        best_cost = cost;
        best = {d.values(j), shape};
      }
    }
    return best;
  }

  const ModalStructure& structure_;
  const AeroReference& reference_;
  double density_;
  const InVacuoModes& modes_;
  InterpolatedAero aero_;
  Eigen::PartialPivLU<Matrix> mass_lu_;
  Matrix damping_;
};

void CheckTable(const AeroelasticPlant& plant, const AeroTable& table) {
  const int n_s = plant.structure.num_structural(), n_c = plant.structure.num_controls();
  std::ostringstream msg;
  if (table.num_frequencies() < 2 ||
      static_cast<int>(table.matrices.size()) != table.num_frequencies()) {
    msg << "p-k: the table needs at least 2 reduced frequencies with one matrix each; found "
        << table.num_frequencies() << " and " << table.matrices.size();
  } else if (table.reduced_frequencies.front() != 0.0) {
    msg << "p-k: divergence needs Q at k = 0; the table starts at k = "
        << table.reduced_frequencies.front();
  } else {
    for (const Eigen::MatrixXcd& q : table.matrices) {
      if (q.rows() != n_s || q.cols() != n_s + n_c) {
        msg << "p-k: table matrices are " << q.rows() << "x" << q.cols() << ", expected " << n_s
            << "x" << n_s + n_c;
        break;
      }
    }
  }
  if (!msg.str().empty()) throw std::invalid_argument(msg.str());
}

void CheckMass(const ModalStructure& structure) {
  const Eigen::PartialPivLU<Matrix> lu(structure.mass);
  const double rcond = lu.rcond();
  if (rcond >= 1e-12) return;
  std::ostringstream msg;
  msg << "p-k: mass matrix is singular (rcond " << rcond << ")";
  throw NumericalError(msg.str());
}

double Damping(std::complex<double> s) {
  return s.imag() == 0.0 ? std::numeric_limits<double>::quiet_NaN()
                         : 2.0 * s.real() / std::abs(s.imag());
}

// Follows one mode over the velocities from its in-vacuo root; `points` keeps the shapes, one
// per velocity. Below the speed at which the mode's in-vacuo reduced frequency b omega / V
// enters the table, p-k has no aerodynamics to use: those points are NaN, not extrapolated.
PkModeTrack TrackMode(const PkSolver& solver, const InVacuoModes& modes, int mode,
                      const std::vector<double>& velocities, std::vector<PkPoint>* points_out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PkModeTrack track;
  track.mode = modes.names[mode];
  PkPoint start{std::complex<double>(0.0, modes.frequencies_rad_s(mode)),
                modes.shapes.col(mode).cast<std::complex<double>>().normalized()};
  std::vector<PkPoint> tracked;
  for (std::size_t i = 0; i < velocities.size(); ++i) {
    if (tracked.empty() &&
        solver.ReducedFrequency(start.s, velocities[i]) > solver.aero().k_max()) {
      points_out->push_back({std::complex<double>(nan, nan), start.shape});
      track.eigenvalues.push_back(points_out->back().s);
      track.damping.push_back(nan);
      track.frequency_rad_s.push_back(nan);
      track.reduced_frequency.push_back(nan);
      continue;
    }
    if (tracked.size() >= 2) {
      const double t = (velocities[i] - velocities[i - 1]) / (velocities[i - 1] - velocities[i - 2]);
      start = tracked.back();
      start.s += t * (tracked.back().s - tracked[tracked.size() - 2].s);
    } else if (!tracked.empty()) {
      start = tracked.back();
    }
    tracked.push_back(solver.Solve(mode, velocities[i], start));
    points_out->push_back(tracked.back());
    const std::complex<double> s = tracked.back().s;
    track.eigenvalues.push_back(s);
    track.damping.push_back(Damping(s));
    track.frequency_rad_s.push_back(std::abs(s.imag()));
    track.reduced_frequency.push_back(solver.ReducedFrequency(s, velocities[i]));
  }
  return track;
}

// Refines a sign change of Re(s) of one mode between two velocities.
Crossing RefineFlutter(const PkSolver& solver, int mode, const std::string& name,
                       double semichord, double v_a, const PkPoint& a, double v_z,
                       const PkPoint& z, double tolerance) {
  struct Sample {
    double velocity;
    PkPoint point;
  };
  std::vector<Sample> samples = {{v_a, a}, {v_z, z}};
  auto evaluate = [&](double velocity) {
    std::vector<const Sample*> nearest;
    for (const Sample& s : samples) nearest.push_back(&s);
    std::partial_sort(nearest.begin(), nearest.begin() + 2, nearest.end(),
                      [velocity](const Sample* x, const Sample* y) {
                        return std::abs(x->velocity - velocity) < std::abs(y->velocity - velocity);
                      });
    const double t = (velocity - nearest[0]->velocity) /
                     (nearest[1]->velocity - nearest[0]->velocity);
    PkPoint start = nearest[0]->point;
    start.s += t * (nearest[1]->point.s - nearest[0]->point.s);
    samples.push_back({velocity, solver.Solve(mode, velocity, start)});
    return samples.back().point.s.real();
  };
  const BracketedRoot root =
      FindBracketedRoot(evaluate, v_a, v_z, a.s.real(), z.s.real(), tolerance);
  auto at_root = std::find_if(samples.begin(), samples.end(),
                              [&root](const Sample& s) { return s.velocity == root.x; });
  if (at_root == samples.end()) {
    evaluate(root.x);
    at_root = samples.end() - 1;
  }
  const std::complex<double> s = at_root->point.s;
  Crossing crossing;
  crossing.kind = Crossing::Kind::kFlutter;
  crossing.method = "p-k";
  crossing.speed = root.x;
  crossing.frequency_rad_s = std::abs(s.imag());
  crossing.reduced_frequency = semichord * crossing.frequency_rad_s / root.x;
  crossing.mode = name;
  crossing.destabilizing = z.s.real() > a.s.real();
  crossing.eigenvalue = s;
  return crossing;
}

std::vector<Crossing> FindDivergence(const AeroelasticPlant& plant, const InterpolatedAero& aero,
                                     const InVacuoModes& modes, const FlutterOptions& options) {
  const Matrix& stiffness = plant.structure.stiffness;
  const Matrix aero_stiffness = plant.reference.reference_area * aero.Real(0.0);
  // K q = q_dyn (A_ref Q_R(0)) q: eigenvalues alpha / beta are the dynamic pressures; beta = 0
  // (no steady aerodynamic stiffness in that direction) means none.
  Eigen::GeneralizedEigenSolver<Matrix> solver(stiffness, aero_stiffness, false);
  std::vector<Crossing> crossings;
  for (Eigen::Index i = 0; i < solver.alphas().size(); ++i) {
    const std::complex<double> alpha = solver.alphas()(i);
    const double beta = solver.betas()(i);
    if (beta == 0.0 || std::abs(alpha.imag()) > 1e-10 * std::abs(alpha)) continue;
    const double dynamic_pressure = alpha.real() / beta;
    if (!(dynamic_pressure > 0.0)) continue;
    const double speed = std::sqrt(2.0 * dynamic_pressure / options.density);
    if (speed < options.velocities.front() || speed > options.velocities.back()) continue;
    const Eigen::JacobiSVD<Matrix> svd(stiffness - dynamic_pressure * aero_stiffness,
                                       Eigen::ComputeFullV);
    const Eigen::VectorXcd shape =
        svd.matrixV().col(stiffness.cols() - 1).cast<std::complex<double>>();
    Crossing crossing;
    crossing.kind = Crossing::Kind::kDivergence;
    crossing.method = "p-k";
    crossing.speed = speed;
    crossing.mode = modes.names[modes.DominantMode(shape, InVacuoModes::Measure::kStrain)];
    crossing.destabilizing = true;
    crossings.push_back(crossing);
  }
  return crossings;
}

}  // namespace

PkResult RunPkAnalysis(const AeroelasticPlant& plant, const AeroTable& table,
                       const FlutterOptions& options) {
  CheckFlutterOptions(options, "p-k");
  CheckTable(plant, table);
  CheckMass(plant.structure);
  const InVacuoModes modes = ComputeInVacuoModes(plant.structure, plant.units);
  const PkSolver solver(plant, table, options.density, modes);
  PkResult result;
  result.density = options.density;
  result.velocities = options.velocities;
  result.crossings = FindDivergence(plant, solver.aero(), modes, options);
  const std::vector<double>& v = options.velocities;
  for (int mode = 0; mode < plant.structure.num_structural(); ++mode) {
    std::vector<PkPoint> points;
    result.modes.push_back(TrackMode(solver, modes, mode, v, &points));
    for (std::size_t i = 0; i + 1 < v.size(); ++i) {
      const std::complex<double> a = points[i].s, z = points[i + 1].s;
      // A real root through s = 0 is the divergence found exactly above.
      if ((a.real() > 0.0) == (z.real() > 0.0) || a.imag() == 0.0 || z.imag() == 0.0) continue;
      result.crossings.push_back(RefineFlutter(solver, mode, modes.names[mode],
                                               plant.reference.semichord, v[i], points[i],
                                               v[i + 1], points[i + 1], options.speed_tolerance));
    }
  }
  std::stable_sort(result.crossings.begin(), result.crossings.end(),
                   [](const Crossing& x, const Crossing& y) { return x.speed < y.speed; });
  return result;
}

}  // namespace adam
