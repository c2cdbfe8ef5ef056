#pragma once
// Undamped in-vacuo modes of the structure, K phi = omega^2 M phi, used to name the branches of a
// root locus and the modes of a p-k analysis after the structural mode they start from.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "models/aeroelastic_plant.h"

namespace adam {

struct InVacuoModes {
  Eigen::VectorXd frequencies_rad_s;  // ascending; a rigid-body (or unstable) mode gives 0
  Eigen::MatrixXd shapes;             // columns phi_i, unit generalized mass phi^T M phi = 1
  // "mode 1 (h/b, 6.37 Hz)": number, dominant coordinate, frequency. When the coordinates are
  // themselves the modes (M and K diagonal), simply the coordinate's name.
  std::vector<std::string> names;

  // The mode that dominates a structural response q, judged by the modal amplitudes
  // c_i = phi_i^T M q: for a vibration by |c_i| (equal shares of kinetic energy per unit
  // amplitude), for a static deflection by its share of strain energy omega_i^2 |c_i|^2.
  enum class Measure { kKinetic, kStrain };
  int DominantMode(const Eigen::VectorXcd& q, Measure measure = Measure::kKinetic) const;

 private:
  friend InVacuoModes ComputeInVacuoModes(const ModalStructure&, const UnitSystem&);
  Eigen::MatrixXd modal_projector_;  // Phi^T M
};

// Throws std::invalid_argument if M or K is not n_s x n_s, NumericalError if M is not positive
// definite. Frequencies print in Hz when units.time is "s", else in cycles per time unit.
InVacuoModes ComputeInVacuoModes(const ModalStructure& structure, const UnitSystem& units);

// The plant in modal coordinates xi (q = shapes xi), as a finite-element model is handed over:
// M, C, K by congruence (shapes^T M shapes, ..., symmetric, their off-diagonal round-off below
// 1e-9 of sqrt(|X_ii X_jj|) set to zero, so that in-vacuo modes give diagonal matrices), the
// control couplings shapes^T M_sc, ...,
// each table's structural block shapes^T Q_ss shapes and its control and gust columns
// shapes^T Q. Coordinates "mode_1", "mode_2", ... (dimensionless). Throws
// std::invalid_argument when the shapes do not have n_s rows, and for structural damping g,
// which is defined per physical coordinate and has no congruent modal form.
AeroelasticPlant ProjectOnModes(const AeroelasticPlant& plant, const Eigen::MatrixXd& shapes);

}  // namespace adam
