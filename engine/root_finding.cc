#include "engine/root_finding.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/errors.h"

namespace adam {
namespace {

bool OppositeSigns(double a, double b) { return (a <= 0.0 && b >= 0.0) || (a >= 0.0 && b <= 0.0); }

double BracketTolerance(double lo, double hi, double relative_tolerance) {
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  return magnitude > 0.0 ? relative_tolerance * magnitude : relative_tolerance;
}

}  // namespace

BracketedRoot FindBracketedRoot(const std::function<double(double)>& f, double lo, double hi,
                                double f_lo, double f_hi, double relative_tolerance,
                                int max_evaluations) {
  if (!OppositeSigns(f_lo, f_hi) || std::isnan(f_lo) || std::isnan(f_hi)) {
    std::ostringstream msg;
    msg << "FindBracketedRoot: f(" << lo << ") = " << f_lo << " and f(" << hi << ") = " << f_hi
        << " do not bracket a sign change";
    throw std::invalid_argument(msg.str());
  }
  if (f_lo == 0.0) return {lo, 0.0, 0};
  if (f_hi == 0.0) return {hi, 0.0, 0};
  // [s, t] brackets the root. ws and wt are the weights regula falsi uses: the true values,
  // except that Illinois halves the weight of an end that is kept twice in a row.
  double s = lo, fs = f_lo, ws = f_lo, t = hi, ft = f_hi, wt = f_hi;
  int kept = 0;  // -1: s was kept last step, +1: t was kept
  double width_two_steps_ago = std::abs(t - s), width_one_step_ago = width_two_steps_ago;
  for (int evaluations = 1; evaluations <= max_evaluations; ++evaluations) {
    const double width = std::abs(t - s);
    double r = (ws * t - wt * s) / (ws - wt);
    // Regula falsi that has not halved the bracket in two steps is stalling: bisect.
    const bool stalled = evaluations > 2 && width > 0.5 * width_two_steps_ago;
    if (stalled || !(r > std::min(s, t) && r < std::max(s, t))) r = 0.5 * (s + t);
    // Keep at least half the tolerance from either end (as Brent does), so that a converged
    // iterate closes the bracket on the next step instead of creeping up on one end.
    const double margin = 0.5 * BracketTolerance(s, t, relative_tolerance);
    const double direction = t > s ? 1.0 : -1.0;
    if (std::abs(r - s) < margin) r = s + direction * margin;
    if (std::abs(t - r) < margin) r = t - direction * margin;
    width_two_steps_ago = width_one_step_ago;
    width_one_step_ago = width;
    const double fr = f(r);
    if (std::isnan(fr)) {
      std::ostringstream msg;
      msg << "FindBracketedRoot: f(" << r << ") is NaN";
      throw NumericalError(msg.str());
    }
    if (fr == 0.0) return {r, fr, evaluations};
    if (OppositeSigns(fr, fs)) {
      t = r;
      ft = wt = fr;
      if (kept == -1) ws *= 0.5;
      kept = -1;
    } else {
      s = r;
      fs = ws = fr;
      if (kept == +1) wt *= 0.5;
      kept = +1;
    }
    if (std::abs(t - s) <= BracketTolerance(s, t, relative_tolerance)) {
      return std::abs(fs) < std::abs(ft) ? BracketedRoot{s, fs, evaluations}
                                         : BracketedRoot{t, ft, evaluations};
    }
  }
  std::ostringstream msg;
  msg << "FindBracketedRoot: no convergence to relative tolerance " << relative_tolerance
      << " in " << max_evaluations << " evaluations; bracket [" << std::min(s, t) << ", "
      << std::max(s, t) << "]";
  throw NumericalError(msg.str());
}

}  // namespace adam
