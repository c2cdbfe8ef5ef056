#pragma once
// Piecewise-cubic interpolation of several functions sampled at the same abscissae.
#include <vector>

#include <Eigen/Dense>

namespace adam {

// The not-a-knot cubic spline (de Boor): C2, and the third derivative is also continuous at the
// second and the second-to-last knot, so the error is O(h^4) up to the ends without any end
// slope having to be known. With 3 points it is the interpolating parabola, with 2 the line.
// Outside [x.front(), x.back()] the end pieces are continued (the caller decides whether it
// may extrapolate).
class CubicSpline {
 public:
  // x strictly increasing with at least 2 entries; values has one row per x and one column
  // per function. Throws std::invalid_argument otherwise.
  CubicSpline(std::vector<double> x, Eigen::MatrixXd values);

  Eigen::RowVectorXd Evaluate(double x) const;
  Eigen::RowVectorXd Derivative(double x) const;

  double x_min() const { return x_.front(); }
  double x_max() const { return x_.back(); }
  int num_functions() const { return static_cast<int>(values_.cols()); }

 private:
  int FindInterval(double x) const;

  std::vector<double> x_;
  Eigen::MatrixXd values_;
  Eigen::MatrixXd second_derivatives_;  // S''(x_i), same layout as values_
};

}  // namespace adam
