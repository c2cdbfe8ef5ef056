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

}  // namespace adam
