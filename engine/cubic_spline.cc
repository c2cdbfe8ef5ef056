#include "engine/cubic_spline.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace adam {
namespace {

void CheckAbscissae(const std::vector<double>& x, const Eigen::MatrixXd& values) {
  std::ostringstream msg;
  if (x.size() < 2) {
    msg << "CubicSpline: " << x.size() << " abscissae, need at least 2";
  } else if (static_cast<Eigen::Index>(x.size()) != values.rows()) {
    msg << "CubicSpline: " << x.size() << " abscissae but values has " << values.rows()
        << " rows";
  } else {
    for (std::size_t i = 1; i < x.size(); ++i) {
      if (!(x[i] > x[i - 1])) {
        msg << "CubicSpline: abscissae must increase strictly; x[" << i - 1 << "] = " << x[i - 1]
            << ", x[" << i << "] = " << x[i];
        break;
      }
    }
  }
  if (!msg.str().empty()) throw std::invalid_argument(msg.str());
}

// Second derivatives of the not-a-knot spline: the usual C2 equations at the interior knots,
// and equal third derivatives on both sides of knots 1 and n-2.
Eigen::MatrixXd NotAKnotSecondDerivatives(const std::vector<double>& x,
                                          const Eigen::MatrixXd& y) {
  const int n = static_cast<int>(x.size());
  if (n == 2) return Eigen::MatrixXd::Zero(2, y.cols());
  if (n == 3) {
    const double h0 = x[1] - x[0], h1 = x[2] - x[1];
    const Eigen::RowVectorXd curvature =
        2.0 * ((y.row(2) - y.row(1)) / h1 - (y.row(1) - y.row(0)) / h0) / (h0 + h1);
    return curvature.replicate(3, 1);
  }
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, y.cols());
  std::vector<double> h(n - 1);
  for (int i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i];
  system(0, 0) = h[1];
  system(0, 1) = -(h[0] + h[1]);
  system(0, 2) = h[0];
  system(n - 1, n - 3) = h[n - 2];
  system(n - 1, n - 2) = -(h[n - 3] + h[n - 2]);
  system(n - 1, n - 1) = h[n - 3];
  for (int i = 1; i + 1 < n; ++i) {
    system(i, i - 1) = h[i - 1];
    system(i, i) = 2.0 * (h[i - 1] + h[i]);
    system(i, i + 1) = h[i];
    rhs.row(i) = 6.0 * ((y.row(i + 1) - y.row(i)) / h[i] - (y.row(i) - y.row(i - 1)) / h[i - 1]);
  }
  return system.partialPivLu().solve(rhs);
}

}  // namespace

CubicSpline::CubicSpline(std::vector<double> x, Eigen::MatrixXd values)
    : x_(std::move(x)), values_(std::move(values)) {
  CheckAbscissae(x_, values_);
  second_derivatives_ = NotAKnotSecondDerivatives(x_, values_);
}

int CubicSpline::FindInterval(double x) const {
  const auto upper = std::upper_bound(x_.begin(), x_.end(), x);
  const int index = static_cast<int>(upper - x_.begin()) - 1;
  return std::clamp(index, 0, static_cast<int>(x_.size()) - 2);
}

Eigen::RowVectorXd CubicSpline::Evaluate(double x) const {
  const int i = FindInterval(x);
  const double h = x_[i + 1] - x_[i], left = x_[i + 1] - x, right = x - x_[i];
  const auto m0 = second_derivatives_.row(i), m1 = second_derivatives_.row(i + 1);
  return (m0 * (left * left * left) + m1 * (right * right * right)) / (6.0 * h) +
         (values_.row(i) / h - m0 * (h / 6.0)) * left +
         (values_.row(i + 1) / h - m1 * (h / 6.0)) * right;
}

Eigen::RowVectorXd CubicSpline::Derivative(double x) const {
  const int i = FindInterval(x);
  const double h = x_[i + 1] - x_[i], left = x_[i + 1] - x, right = x - x_[i];
  const auto m0 = second_derivatives_.row(i), m1 = second_derivatives_.row(i + 1);
  return (m1 * (right * right) - m0 * (left * left)) / (2.0 * h) +
         (values_.row(i + 1) - values_.row(i)) / h - (m1 - m0) * (h / 6.0);
}

}  // namespace adam
