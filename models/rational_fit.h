#pragma once
// Rational function approximations of tabulated generalized aerodynamic forces Q(ik), in the
// nondimensional Laplace variable p = ik = s b / V.
//
//  Roger:  Q(p) = A0 + A1 p + A2 p^2 + sum_j A_{j+2} p / (p + beta_j),   A0 = Q(0) exactly.
//  Pade (ADAM Eq. 3-4): Q_ij(p) = N_ij(p) / D(p),  N_ij(p) = sum_{m=0..n} N_m,ij p^m,
//          D(p) = 1 + d_1 p + ... + d_d p^d common to every element, n + d + 1 <= 15.
#include <complex>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "models/aeroelastic_plant.h"

namespace adam {

// Error of a fit against the table, per element (rows x columns of Q).
struct FitErrors {
  Eigen::MatrixXd max_relative_to_element;  // max_k |Qfit - Q| / max_k |Q_ij|
  Eigen::MatrixXd rms_relative_to_element;  // rms_k |Qfit - Q| / max_k |Q_ij|
  Eigen::MatrixXd max_relative_to_norm;     // max_k |Qfit - Q| / max_k ||Q(ik)||_2
  Eigen::MatrixXd rms_relative_to_norm;     // rms_k |Qfit - Q| / max_k ||Q(ik)||_2
  double worst_relative_to_norm() const { return max_relative_to_norm.maxCoeff(); }
};

struct RogerFit {
  std::vector<double> lags;                      // beta_j > 0 (nondimensional)
  std::vector<Eigen::MatrixXd> coefficients;     // A0, A1, A2, A3 ... A_{L+2}
  double k_min = 0.0, k_max = 0.0;               // k range the fit used
  FitErrors errors;

  Eigen::MatrixXcd Evaluate(std::complex<double> p) const;
};

struct PadeFit {
  int numerator_order = 0, denominator_order = 0;
  Eigen::VectorXd denominator;                   // 1, d_1, ..., d_d
  std::vector<Eigen::MatrixXd> numerator;        // N_0 ... N_n
  double k_min = 0.0, k_max = 0.0;               // k range (sub-range) the fit used
  FitErrors errors;

  Eigen::MatrixXcd Evaluate(std::complex<double> p) const;
};

using AeroFit = std::variant<RogerFit, PadeFit>;

// "roger" or "pade", as in the deck and the JSON table.
std::string FitKindName(const AeroFit& fit);

}  // namespace adam
