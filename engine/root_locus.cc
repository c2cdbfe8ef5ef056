#include "engine/root_locus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/linear_assignment.h"
#include "engine/root_finding.h"

namespace adam {
namespace {

// Eigenvalues closer than this (relative) are numerically one repeated eigenvalue: which copy
// a branch takes does not matter, so they never make a step ambiguous.
constexpr double kRepeatedEigenvalueTolerance = 1e-10;
// Relative distances are taken against |lambda| + floor, floor = this times the spectral radius,
// so that a root passing through zero keeps a finite, comparable cost.
constexpr double kDistanceFloor = 1e-8;

void CheckGrid(const std::vector<double>& parameters) {
  std::ostringstream msg;
  if (parameters.empty()) msg << "TrackRootLocus: the parameter grid is empty";
  for (std::size_t i = 1; i < parameters.size() && msg.str().empty(); ++i) {
    if (!(parameters[i] > parameters[i - 1])) {
      msg << "TrackRootLocus: parameters must increase strictly; P[" << i - 1
          << "] = " << parameters[i - 1] << ", P[" << i << "] = " << parameters[i];
    }
  }
  if (!msg.str().empty()) throw std::invalid_argument(msg.str());
}

double DistanceFloor(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  const double radius = std::max(a.size() ? a.cwiseAbs().maxCoeff() : 0.0,
                                 b.size() ? b.cwiseAbs().maxCoeff() : 0.0);
  return kDistanceFloor * radius + std::numeric_limits<double>::min();
}

// MAC(b, j) between unit-norm reference vectors (columns) and candidate vectors (columns).
Eigen::MatrixXd ComputeMac(const Eigen::MatrixXcd& reference, const Eigen::MatrixXcd& candidates) {
  return (reference.adjoint() * candidates).cwiseAbs2();
}

// A matrix function and its eigen decomposition at a trial parameter, with size checks.
class EigenSampler {
 public:
  EigenSampler(const ParameterizedMatrix& matrix, EigenBackend backend)
      : matrix_(matrix), backend_(backend) {}

  EigenDecomposition Solve(double parameter) {
    const Eigen::MatrixXd a = matrix_(parameter);
    if (size_ < 0) size_ = a.rows();
    if (a.rows() != size_ || a.cols() != size_) {
      std::ostringstream msg;
      msg << "TrackRootLocus: A(P) at P = " << parameter << " is " << a.rows() << "x" << a.cols()
          << ", expected " << size_ << "x" << size_;
      throw std::invalid_argument(msg.str());
    }
    return ComputeEigenDecomposition(a, backend_);
  }

 private:
  const ParameterizedMatrix& matrix_;
  EigenBackend backend_;
  Eigen::Index size_ = -1;
};

struct PathPoint {
  double parameter;
  Eigen::VectorXcd values;  // in branch order
};

// Follows every branch over the grid, halving ambiguous steps.
class BranchTracker {
 public:
  BranchTracker(EigenSampler* sampler, const RootLocusOptions& options)
      : sampler_(sampler), options_(options) {}

  void Start(double parameter) {
    EigenDecomposition d = sampler_->Solve(parameter);
    current_parameter_ = parameter;
    current_ = d.values;
    vectors_ = std::move(d.vectors);
    path_.push_back({parameter, current_});
  }

  void AdvanceTo(double parameter) { Advance(parameter, sampler_->Solve(parameter), 0); }

  const Eigen::MatrixXcd& vectors() const { return vectors_; }
  const Eigen::VectorXcd& current() const { return current_; }
  const std::vector<PathPoint>& path() const { return path_; }
  int num_subdivisions() const { return num_subdivisions_; }

 private:
  Eigen::VectorXcd Predict(double parameter) const {
    if (!has_previous_) return current_;
    const double t = (parameter - current_parameter_) / (current_parameter_ - previous_parameter_);
    return current_ + t * (current_ - previous_);
  }

  void Advance(double parameter, EigenDecomposition decomposition, int depth) {
    const Eigen::VectorXcd predicted = Predict(parameter);
    bool ambiguous = false;
    const std::vector<int> match = Match(predicted, decomposition, &ambiguous);
    if (ambiguous && depth < options_.max_subdivision_depth) {
      const double middle = 0.5 * (current_parameter_ + parameter);
      ++num_subdivisions_;
      Advance(middle, sampler_->Solve(middle), depth + 1);
      Advance(parameter, std::move(decomposition), depth + 1);
      return;
    }
    previous_ = current_;
    previous_parameter_ = current_parameter_;
    has_previous_ = true;
    current_parameter_ = parameter;
    for (Eigen::Index b = 0; b < current_.size(); ++b) {
      current_(b) = decomposition.values(match[b]);
      vectors_.col(b) = decomposition.vectors.col(match[b]);
    }
    path_.push_back({parameter, current_});
  }

  std::vector<int> Match(const Eigen::VectorXcd& predicted, const EigenDecomposition& d,
                         bool* ambiguous) const {
    const Eigen::Index n = predicted.size();
    const double floor = DistanceFloor(predicted, d.values);
    const Eigen::MatrixXd mac = ComputeMac(vectors_, d.vectors);
    Eigen::MatrixXd distance(n, n);
    for (Eigen::Index b = 0; b < n; ++b) {
      for (Eigen::Index j = 0; j < n; ++j) distance(b, j) = std::abs(d.values(j) - predicted(b));
    }
    Eigen::MatrixXd cost(n, n);
    for (Eigen::Index b = 0; b < n; ++b) {
      const double scale = std::abs(predicted(b)) + floor;
      cost.row(b) = distance.row(b) / scale +
                    options_.mac_weight * (1.0 - mac.row(b).array()).matrix();
    }
    const std::vector<int> match = SolveLinearAssignment(cost);
    *ambiguous = false;
    for (Eigen::Index b = 0; b < n && !*ambiguous; ++b) {
      const int chosen = match[b];
      const double error = distance(b, chosen);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == chosen) continue;
        const double separation = std::abs(d.values(j) - d.values(chosen));
        if (separation <= kRepeatedEigenvalueTolerance * (std::abs(d.values(chosen)) + floor)) {
          continue;
        }
        const bool nearest = error <= options_.ambiguity_ratio * distance(b, j);
        const bool most_similar = mac(b, chosen) - mac(b, j) >= options_.mac_margin;
        if (!nearest && !most_similar) {
          *ambiguous = true;
          break;
        }
      }
    }
    return match;
  }

  EigenSampler* sampler_;
  const RootLocusOptions& options_;
  Eigen::VectorXcd current_, previous_;
  Eigen::MatrixXcd vectors_;
  double current_parameter_ = 0.0, previous_parameter_ = 0.0;
  bool has_previous_ = false;
  std::vector<PathPoint> path_;
  int num_subdivisions_ = 0;
};

// Follows one branch inside a bracket: at a trial P the branch is the eigenvalue nearest the
// linear interpolation of the two nearest samples, weighted by similarity to the nearest one.
class SingleBranchFollower {
 public:
  SingleBranchFollower(EigenSampler* sampler, const RootLocusOptions& options)
      : sampler_(sampler), options_(options) {}

  // Re-solves at a path point and picks the eigenvalue the tracker recorded there.
  void Anchor(double parameter, std::complex<double> recorded) {
    const EigenDecomposition d = sampler_->Solve(parameter);
    Eigen::Index j = 0;
    (d.values.array() - recorded).abs().minCoeff(&j);
    samples_.push_back({parameter, d.values(j), d.vectors.col(j)});
  }

  double Evaluate(double parameter) {
    const EigenDecomposition d = sampler_->Solve(parameter);
    std::vector<const Sample*> nearest;
    for (const Sample& s : samples_) nearest.push_back(&s);
    std::partial_sort(nearest.begin(), nearest.begin() + 2, nearest.end(),
                      [parameter](const Sample* a, const Sample* b) {
                        return std::abs(a->parameter - parameter) <
                               std::abs(b->parameter - parameter);
                      });
    const Sample& first = *nearest[0];
    const Sample& second = *nearest[1];
    const double t = (parameter - first.parameter) / (second.parameter - first.parameter);
    const std::complex<double> predicted = first.value + t * (second.value - first.value);
    const double scale = std::abs(predicted) + DistanceFloor(d.values, d.values);
    const Eigen::VectorXd mac = (d.vectors.adjoint() * first.vector).cwiseAbs2();
    Eigen::Index best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < d.values.size(); ++j) {
      const double cost =
          std::abs(d.values(j) - predicted) / scale + options_.mac_weight * (1.0 - mac(j));
      if (cost < best_cost) {
        best_cost = cost;
        best = j;
      }
    }
    samples_.push_back({parameter, d.values(best), d.vectors.col(best)});
    return StabilityFunction(d.values(best), options_.boundary);
  }

  // The sample at exactly this parameter (evaluating it if the root finder stopped elsewhere).
  std::pair<std::complex<double>, Eigen::VectorXcd> At(double parameter) {
    for (const Sample& s : samples_) {
      if (s.parameter == parameter) return {s.value, s.vector};
    }
    Evaluate(parameter);
    return {samples_.back().value, samples_.back().vector};
  }

 private:
  struct Sample {
    double parameter;
    std::complex<double> value;
    Eigen::VectorXcd vector;
  };
  EigenSampler* sampler_;
  const RootLocusOptions& options_;
  std::vector<Sample> samples_;
};

double BoundaryScale(const PathPoint& a, const PathPoint& b, StabilityBoundary boundary) {
  if (boundary == StabilityBoundary::kDiscrete) return 1.0;
  return std::max(a.values.cwiseAbs().maxCoeff(), b.values.cwiseAbs().maxCoeff());
}

// Refines a sign change of branch b between path points a and z; false if it is the Im < 0
// member of an oscillatory pair.
bool RefineCrossing(EigenSampler* sampler, const RootLocusOptions& options, int branch,
                    const PathPoint& a, const PathPoint& z, RootCrossing* crossing) {
  SingleBranchFollower follower(sampler, options);
  follower.Anchor(a.parameter, a.values(branch));
  follower.Anchor(z.parameter, z.values(branch));
  const double f_a = StabilityFunction(a.values(branch), options.boundary);
  const double f_z = StabilityFunction(z.values(branch), options.boundary);
  const BracketedRoot root =
      FindBracketedRoot([&follower](double p) { return follower.Evaluate(p); }, a.parameter,
                        z.parameter, f_a, f_z, options.crossing_tolerance);
  auto [value, vector] = follower.At(root.x);
  const bool real = value.imag() == 0.0;
  if (!real && value.imag() < 0.0) return false;
  crossing->type = real ? RootCrossing::Type::kReal : RootCrossing::Type::kOscillatory;
  crossing->branch = branch;
  crossing->parameter = root.x;
  crossing->eigenvalue = value;
  crossing->eigenvector = std::move(vector);
  crossing->destabilizing = f_z > f_a;
  return true;
}

std::vector<RootCrossing> FindCrossings(EigenSampler* sampler, const RootLocusOptions& options,
                                        const std::vector<PathPoint>& path) {
  std::vector<RootCrossing> crossings;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const PathPoint& a = path[i];
    const PathPoint& z = path[i + 1];
    const double noise = options.zero_tolerance * BoundaryScale(a, z, options.boundary);
    for (Eigen::Index b = 0; b < a.values.size(); ++b) {
      const double f_a = StabilityFunction(a.values(b), options.boundary);
      const double f_z = StabilityFunction(z.values(b), options.boundary);
      if ((f_a > 0.0) == (f_z > 0.0)) continue;
      if (std::max(std::abs(f_a), std::abs(f_z)) <= noise) continue;
      // The lower member of a pair that stays complex is never reported: do not refine it.
      if (a.values(b).imag() < 0.0 && z.values(b).imag() < 0.0) continue;
      RootCrossing crossing;
      if (RefineCrossing(sampler, options, static_cast<int>(b), a, z, &crossing)) {
        crossings.push_back(std::move(crossing));
      }
    }
  }
  std::stable_sort(crossings.begin(), crossings.end(),
                   [](const RootCrossing& x, const RootCrossing& y) {
                     return x.parameter < y.parameter;
                   });
  return crossings;
}

}  // namespace

double StabilityFunction(std::complex<double> eigenvalue, StabilityBoundary boundary) {
  return boundary == StabilityBoundary::kContinuous ? eigenvalue.real()
                                                    : std::abs(eigenvalue) - 1.0;
}

RootLocus TrackRootLocus(const ParameterizedMatrix& matrix, const std::vector<double>& parameters,
                         const RootLocusOptions& options) {
  CheckGrid(parameters);
  EigenSampler sampler(matrix, options.backend);
  BranchTracker tracker(&sampler, options);
  tracker.Start(parameters.front());
  RootLocus locus;
  locus.parameters = parameters;
  locus.initial_eigenvectors = tracker.vectors();
  locus.eigenvalues.resize(tracker.current().size(), static_cast<Eigen::Index>(parameters.size()));
  locus.eigenvalues.col(0) = tracker.current();
  for (std::size_t i = 1; i < parameters.size(); ++i) {
    tracker.AdvanceTo(parameters[i]);
    locus.eigenvalues.col(static_cast<Eigen::Index>(i)) = tracker.current();
  }
  locus.num_subdivisions = tracker.num_subdivisions();
  locus.crossings = FindCrossings(&sampler, options, tracker.path());
  return locus;
}

}  // namespace adam
