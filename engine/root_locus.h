#pragma once
// Eigenvalue branches of a parameterised real matrix A(P) over an increasing grid of P, and the
// points where a branch crosses the stability boundary.
//
// Tracking. From one accepted point to the next, each branch predicts its eigenvalue by linear
// extrapolation from its last two points, and the new eigenvalues are assigned to branches by
// the optimal (Hungarian) solution of
//   cost(b, j) = |lambda_j - lambda_pred_b| / (|lambda_pred_b| + floor) + mac_weight (1 - MAC),
//   MAC = |v_b^H v_j|^2 / (|v_b|^2 |v_j|^2)  (eigenvector similarity to the branch's last one).
// A step is ambiguous when a branch's match is neither clearly the nearest (its prediction
// error exceeds ambiguity_ratio times the distance to a distinct competitor) nor clearly the
// most similar (MAC lead below mac_margin); such a step is halved, at most
// max_subdivision_depth times. Sorting never enters: branches that cross each other in the
// plane keep their identity.
//
// Crossings. Along each branch the stability function f is Re(lambda) (continuous time) or
// |lambda| - 1 (discrete time). Every sign change of f between accepted points is refined on P
// by a safeguarded Illinois iteration (engine/root_finding.h) to crossing_tolerance relative,
// re-solving the eigenproblem at each trial P and following the branch there. A crossing is
// kReal when lambda is real there (divergence; z = +-1 in discrete time), else kOscillatory, in
// which case only the Im >= 0 member of the conjugate pair is reported.
#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "engine/eigen_analysis.h"

namespace adam {

enum class StabilityBoundary {
  kContinuous,  // s plane: stable iff Re(s) < 0
  kDiscrete,    // z plane: stable iff |z| < 1
};

struct RootLocusOptions {
  StabilityBoundary boundary = StabilityBoundary::kContinuous;
  double crossing_tolerance = 1e-9;   // relative on P
  double mac_weight = 1.0;
  double ambiguity_ratio = 0.5;
  double mac_margin = 0.5;
  int max_subdivision_depth = 6;
  // A sign change of f whose |f| stays below zero_tolerance * (spectral radius, or 1 in discrete
  // time) on both sides is round-off on a root that sits on the boundary (a rigid-body mode),
  // not a crossing.
  double zero_tolerance = 1e-10;
  EigenBackend backend = EigenBackend::kLapack;
};

struct RootCrossing {
  enum class Type { kOscillatory, kReal };
  Type type = Type::kOscillatory;
  int branch = 0;
  double parameter = 0.0;
  std::complex<double> eigenvalue;
  Eigen::VectorXcd eigenvector;      // unit 2-norm
  bool destabilizing = true;         // f goes from <= 0 to > 0 as P increases
};

struct RootLocus {
  std::vector<double> parameters;         // the grid as given
  Eigen::MatrixXcd eigenvalues;           // branches x parameters
  Eigen::MatrixXcd initial_eigenvectors;  // column b: branch b's eigenvector at parameters[0]
  std::vector<RootCrossing> crossings;    // ascending in parameter
  int num_subdivisions = 0;               // extra points ambiguous steps needed
};

using ParameterizedMatrix = std::function<Eigen::MatrixXd(double)>;

// Throws std::invalid_argument if the grid is empty or not strictly increasing or A(P) changes
// size or is not square; NumericalError from the eigen analysis.
RootLocus TrackRootLocus(const ParameterizedMatrix& matrix, const std::vector<double>& parameters,
                         const RootLocusOptions& options = {});

// The stability function f above.
double StabilityFunction(std::complex<double> eigenvalue, StabilityBoundary boundary);

}  // namespace adam
