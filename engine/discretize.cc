#include "engine/discretize.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/errors.h"

namespace adam {

ZeroOrderHold DiscretizeZeroOrderHold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double period_s) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n) {
    std::ostringstream msg;
    msg << "DiscretizeZeroOrderHold: A is " << A.rows() << "x" << A.cols() << " and B is "
        << B.rows() << "x" << B.cols() << "; expected A n x n and B n x m";
    throw std::invalid_argument(msg.str());
  }
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    std::ostringstream msg;
    msg << "DiscretizeZeroOrderHold: period_s must be > 0 and finite; found " << period_s;
    throw std::invalid_argument(msg.str());
  }
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = A * period_s;
  augmented.topRightCorner(n, m) = B * period_s;
  const Eigen::MatrixXd exponential = augmented.exp();   // scaling and squaring (Pade 13)
  if (!exponential.allFinite()) {
    std::ostringstream msg;
    msg << "DiscretizeZeroOrderHold: e^(A T) is not finite for T = " << period_s
        << " s (||A T||_1 = " << augmented.topLeftCorner(n, n).cwiseAbs().colwise().sum().maxCoeff()
        << ")";
    throw NumericalError(msg.str());
  }
  return {exponential.topLeftCorner(n, n), exponential.topRightCorner(n, m), period_s};
}

}  // namespace adam
