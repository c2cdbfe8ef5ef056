#include "models/aeroelastic_plant.h"

#include <cmath>
#include <sstream>

namespace adam {

Eigen::MatrixXd ModalStructure::TotalDamping() const {
  Eigen::MatrixXd total = damping;
  if (total.size() == 0) total = Eigen::MatrixXd::Zero(mass.rows(), mass.cols());
  for (Eigen::Index i = 0; i < structural_damping.size(); ++i) {
    total(i, i) += structural_damping(i) * std::sqrt(stiffness(i, i) * mass(i, i));
  }
  return total;
}

std::string DescribeNotSymmetric(const Eigen::MatrixXd& m) {
  const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Index row = 0, col = 0;
  const double worst = (m - m.transpose()).cwiseAbs().maxCoeff(&row, &col);
  // Deck values are typed to a handful of digits; round-off in generated decks is ~1e-15.
  if (worst <= 1e-10 * scale) return "";
  std::ostringstream msg;
  msg << "matrix is not symmetric: element (" << row << "," << col << ") = " << m(row, col)
      << " but (" << col << "," << row << ") = " << m(col, row);
  return msg.str();
}

std::string DescribeNotPositiveDefinite(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  const double smallest = eig.eigenvalues().minCoeff();
  const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
  if (smallest > 1e-12 * largest) return "";
  std::ostringstream msg;
  msg << "matrix is not positive definite: smallest eigenvalue " << smallest << " (largest "
      << largest << ")";
  return msg.str();
}

}  // namespace adam
