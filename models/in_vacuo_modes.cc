#include "models/in_vacuo_modes.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/errors.h"

namespace adam {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool IsDiagonal(const Eigen::MatrixXd& m) {
  return (m - Eigen::MatrixXd(m.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0;
}

// The coordinate that carries most of a mode's kinetic energy, |phi_j| sqrt(M_jj).
int DominantCoordinate(const Eigen::VectorXd& shape, const Eigen::MatrixXd& mass) {
  Eigen::Index j = 0;
  (shape.cwiseAbs().array() * mass.diagonal().cwiseSqrt().array()).maxCoeff(&j);
  return static_cast<int>(j);
}

std::string FrequencyText(double omega_rad_s, const UnitSystem& units) {
  std::ostringstream text;
  text.precision(3);
  text << omega_rad_s / (2.0 * kPi) << (units.time == "s" ? " Hz" : " cycles/" + units.time);
  return text.str();
}

// A congruence of a symmetric matrix, symmetric again, with the off-diagonal terms below
// 1e-9 of sqrt(|X_ii X_jj|) removed: on mass-normalised in-vacuo modes M, K (and a C
// proportional to them) then come out diagonal, as a finite-element model's modal matrices
// are. The eigensolver leaves about 1e-11 there; a coupling of relative size e moves the
// modes by O(e^2), so nothing of 1e-18 is lost.
Eigen::MatrixXd Congruence(const Eigen::MatrixXd& shapes, const Eigen::MatrixXd& x) {
  constexpr double kRoundOff = 1e-9;
  Eigen::MatrixXd result = shapes.transpose() * x * shapes;
  result = 0.5 * (result + result.transpose()).eval();
  for (Eigen::Index j = 0; j < result.cols(); ++j) {
    for (Eigen::Index i = 0; i < result.rows(); ++i) {
      const double scale = std::sqrt(std::abs(result(i, i) * result(j, j)));
      if (i != j && std::abs(result(i, j)) <= kRoundOff * scale) result(i, j) = 0.0;
    }
  }
  return result;
}

}  // namespace

int InVacuoModes::DominantMode(const Eigen::VectorXcd& q, Measure measure) const {
  const Eigen::VectorXd amplitude =
      (modal_projector_.cast<std::complex<double>>() * q).cwiseAbs();
  const Eigen::VectorXd share = measure == Measure::kStrain
                                    ? Eigen::VectorXd(amplitude.cwiseProduct(frequencies_rad_s))
                                    : amplitude;
  Eigen::Index i = 0;
  share.maxCoeff(&i);
  return static_cast<int>(i);
}

InVacuoModes ComputeInVacuoModes(const ModalStructure& structure, const UnitSystem& units) {
  const int n = structure.num_structural();
  const Eigen::MatrixXd& mass = structure.mass;
  const Eigen::MatrixXd& stiffness = structure.stiffness;
  if (mass.rows() != n || mass.cols() != n || stiffness.rows() != n || stiffness.cols() != n) {
    std::ostringstream msg;
    msg << "ComputeInVacuoModes: M is " << mass.rows() << "x" << mass.cols() << " and K is "
        << stiffness.rows() << "x" << stiffness.cols() << " for " << n << " coordinates";
    throw std::invalid_argument(msg.str());
  }
  // The generalized solver reduces with a Cholesky factor of M without reporting its failure.
  const Eigen::LLT<Eigen::MatrixXd> mass_cholesky(mass);
  const std::string not_positive = DescribeNotPositiveDefinite(mass);
  if (mass_cholesky.info() != Eigen::Success || !not_positive.empty()) {
    throw NumericalError("in-vacuo modes: mass " + not_positive);
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(stiffness, mass);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("in-vacuo modes: the generalized eigensolver for K phi = omega^2 M phi "
                         "failed");
  }
  InVacuoModes modes;
  modes.frequencies_rad_s = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  modes.shapes = solver.eigenvectors();
  modes.modal_projector_ = modes.shapes.transpose() * mass;
  const bool coordinates_are_modes = IsDiagonal(mass) && IsDiagonal(stiffness);
  for (int i = 0; i < n; ++i) {
    const std::string& coordinate =
        structure.coordinates[DominantCoordinate(modes.shapes.col(i), mass)];
    if (coordinates_are_modes) {
      modes.names.push_back(coordinate);
    } else {
      modes.names.push_back("mode " + std::to_string(i + 1) + " (" + coordinate + ", " +
                            FrequencyText(modes.frequencies_rad_s(i), units) + ")");
    }
  }
  return modes;
}

AeroelasticPlant ProjectOnModes(const AeroelasticPlant& plant, const Eigen::MatrixXd& shapes) {
  const ModalStructure& physical = plant.structure;
  RequireArgument(shapes.rows() == physical.num_structural() && shapes.cols() >= 1,
                  "modal projection: the shapes need one row per coordinate (" +
                      ToText(physical.num_structural()) + "); found " + ToText(shapes.rows()));
  RequireArgument(physical.structural_damping.size() == 0 && physical.damping_table.empty(),
                  "modal projection: structural damping g has no modal form; give C instead");
  AeroelasticPlant modal = plant;
  ModalStructure& s = modal.structure;
  s.coordinates.clear();
  s.coordinate_units.clear();
  for (Eigen::Index i = 0; i < shapes.cols(); ++i) {
    s.coordinates.push_back("mode_" + std::to_string(i + 1));
  }
  const Eigen::MatrixXd shapes_t = shapes.transpose();
  s.mass = Congruence(shapes, physical.mass);
  s.damping = Congruence(shapes, physical.damping);
  s.stiffness = Congruence(shapes, physical.stiffness);
  if (physical.num_controls() > 0) {
    s.mass_sc = shapes_t * physical.mass_sc;
    s.damping_sc = shapes_t * physical.damping_sc;
    s.stiffness_sc = shapes_t * physical.stiffness_sc;
  }
  const Eigen::MatrixXcd left = shapes_t.cast<std::complex<double>>();
  const Eigen::Index n = physical.num_structural(), m = shapes.cols();
  for (AeroTable& table : modal.tables) {
    for (Eigen::MatrixXcd& q : table.matrices) {
      Eigen::MatrixXcd projected(m, m + q.cols() - n);
      projected.leftCols(m) = left * q.leftCols(n) * shapes.cast<std::complex<double>>();
      projected.rightCols(q.cols() - n) = left * q.rightCols(q.cols() - n);
      q = std::move(projected);
    }
  }
  return modal;
}

}  // namespace adam
