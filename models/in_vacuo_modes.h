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

}  // namespace adam
