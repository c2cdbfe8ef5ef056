#pragma once
// Zero-order-hold discretisation of dx/dt = A x + B u with the input held over each sample
// period T:  x[k+1] = Phi x[k] + Gamma u[k],  Phi = e^(A T),  Gamma = int_0^T e^(A tau) dtau B.
// Both come from one exponential of the augmented matrix (Van Loan):
//   expm([[A, B], [0, 0]] T) = [[Phi, Gamma], [0, I]],
// which stays valid for singular A (integrators), unlike A^-1 (Phi - I) B.
#include <Eigen/Dense>

namespace adam {

struct ZeroOrderHold {
  Eigen::MatrixXd Phi;     // n x n state transition over one period
  Eigen::MatrixXd Gamma;   // n x m response to a unit input held over one period
  double period_s = 0.0;
};

// Throws std::invalid_argument for non-square A, B with the wrong row count or a period that
// is not positive and finite; NumericalError when the exponential overflows (e.g. A T with an
// eigenvalue whose real part is above ~700).
ZeroOrderHold DiscretizeZeroOrderHold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double period_s);

}  // namespace adam
