#pragma once
// A safeguarded scalar root finder for a bracketed sign change.
#include <functional>

namespace adam {

struct BracketedRoot {
  double x = 0.0;       // the root estimate
  double f = 0.0;       // f(x)
  int evaluations = 0;  // calls of f made by the solver
};

// Illinois regula falsi on [lo, hi] with f_lo = f(lo) and f_hi = f(hi) of opposite signs (or
// one of them zero), falling back to bisection whenever the bracket fails to halve in two
// steps, so convergence is never slower than bisection. Stops when the bracket is narrower
// than relative_tolerance * max(|lo|, |hi|) (relative_tolerance itself when both are 0) or f
// vanishes. Throws std::invalid_argument if the ends do not bracket a sign change, and
// NumericalError if max_evaluations does not suffice.
BracketedRoot FindBracketedRoot(const std::function<double(double)>& f, double lo, double hi,
                                double f_lo, double f_hi, double relative_tolerance,
                                int max_evaluations = 200);

}  // namespace adam
