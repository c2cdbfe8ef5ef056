#pragma once
// A Roger function rewritten exactly in ADAM's Pade form, for tests that compare the two
// state-space formulations on one rational function.
#include <vector>

#include <Eigen/Dense>

#include "models/rational_fit.h"

namespace adam::test_cases {

// Polynomials as coefficient vectors, lowest power first.
inline Eigen::VectorXd Multiply(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i) c.segment(i, b.size()) += a(i) * b;
  return c;
}

// The same rational function in ADAM form: D(p) = prod_j (1 + p / beta_j), and
// N(p) = (A0 + A1 p + A2 p^2) D(p) + sum_j A_{j+2} (p / beta_j) prod_{l != j} (1 + p / beta_l).
inline PadeFit RogerAsPade(const RogerFit& roger) {
  const int n_lags = static_cast<int>(roger.lags.size());
  auto factor = [&](int j) { return Eigen::Vector2d(1.0, 1.0 / roger.lags[j]); };
  Eigen::VectorXd denominator = Eigen::VectorXd::Ones(1);
  for (int j = 0; j < n_lags; ++j) denominator = Multiply(denominator, factor(j));
  PadeFit pade;
  pade.denominator_order = n_lags;
  pade.numerator_order = n_lags + 2;
  pade.denominator = denominator;
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(roger.coefficients[0].rows(),
                                                     roger.coefficients[0].cols());
  pade.numerator.assign(n_lags + 3, zero);
  for (int power = 0; power < 3; ++power) {
    for (int m = 0; m <= n_lags; ++m) {
      pade.numerator[power + m] += denominator(m) * roger.coefficients[power];
    }
  }
  for (int j = 0; j < n_lags; ++j) {
    Eigen::VectorXd others = Eigen::VectorXd::Ones(1);
    for (int l = 0; l < n_lags; ++l) {
      if (l != j) others = Multiply(others, factor(l));
    }
    for (Eigen::Index m = 0; m < others.size(); ++m) {
      pade.numerator[m + 1] += (others(m) / roger.lags[j]) * roger.coefficients[j + 3];
    }
  }
  return pade;
}

}  // namespace adam::test_cases
