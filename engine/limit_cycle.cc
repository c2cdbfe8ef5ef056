#include "engine/errors.h"
#include "engine/limit_cycle.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace adam {
namespace {

constexpr Eigen::Index kMinSamples = 8;
// The default floor: below this fraction of the record's largest |y| the remaining motion is
// round-off of a settled state, not an oscillation.
constexpr double kDefaultFloorFraction = 1e-9;

void ThrowIfInvalid(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("AssessOscillation: " + what);
}

// The extreme value near sample k (sign +1: maximum, -1: minimum), refined by the parabola
// through k - 1, k, k + 1 when both neighbours exist.
double RefinedExtreme(const Eigen::VectorXd& y, Eigen::Index k) {
  if (k == 0 || k + 1 >= y.size()) return y[k];
  const double curvature = y[k + 1] - 2.0 * y[k] + y[k - 1];
  if (curvature == 0.0) return y[k];
  const double slope = y[k + 1] - y[k - 1];
  return y[k] - slope * slope / (8.0 * curvature);
}

// Half peak-to-peak of y over samples [begin, end].
double CycleAmplitude(const Eigen::VectorXd& y, Eigen::Index begin, Eigen::Index end) {
  Eigen::Index max_at = 0, min_at = 0;
  const auto part = y.segment(begin, end - begin + 1);
  part.maxCoeff(&max_at);
  part.minCoeff(&min_at);
  return 0.5 * (RefinedExtreme(y, begin + max_at) - RefinedExtreme(y, begin + min_at));
}

}  // namespace

const char* OscillationKindName(OscillationKind kind) {
  switch (kind) {
    case OscillationKind::kLimitCycle: return "limit cycle";
    case OscillationKind::kDecaying: return "decaying";
    case OscillationKind::kGrowing: return "growing";
    case OscillationKind::kNoOscillation: break;
  }
  return "no oscillation";
}

std::string OscillationAssessment::Describe() const {
  std::ostringstream out;
  out << OscillationKindName(kind) << ": amplitude " << amplitude;
  if (cycles > 0) {
    out << ", " << frequency_hz << " Hz over " << cycles << " cycles (amplitude spread "
        << amplitude_spread << ", ratio per cycle " << amplitude_ratio_per_cycle << ")";
  }
  return out.str();
}

OscillationAssessment AssessOscillation(const Eigen::VectorXd& samples, double sample_step_s,
                                        const LimitCycleOptions& options) {
  ThrowIfInvalid(std::isfinite(sample_step_s) && sample_step_s > 0.0,
                 "sample_step_s must be > 0; found " + ToText(sample_step_s));
  ThrowIfInvalid(samples.size() >= kMinSamples,
                 "needs at least " + ToText(kMinSamples) + " samples; found " + ToText(samples.size()));
  ThrowIfInvalid(samples.allFinite(), "the samples contain non-finite values");
  ThrowIfInvalid(options.analysed_fraction > 0.0 && options.analysed_fraction <= 1.0,
                 "analysed_fraction must be in (0, 1]; found " + ToText(options.analysed_fraction));
  ThrowIfInvalid(options.min_cycles >= 2,
                 "min_cycles must be >= 2; found " + ToText(options.min_cycles));
  ThrowIfInvalid(options.amplitude_tolerance > 0.0,
                 "amplitude_tolerance must be > 0; found " + ToText(options.amplitude_tolerance));
  ThrowIfInvalid(options.amplitude_floor >= 0.0,
                 "amplitude_floor must be >= 0; found " + ToText(options.amplitude_floor));

  const Eigen::Index length = std::max<Eigen::Index>(
      3, static_cast<Eigen::Index>(
             std::ceil(options.analysed_fraction * static_cast<double>(samples.size()))));
  const Eigen::VectorXd y = samples.tail(length);
  OscillationAssessment result;
  result.level = 0.5 * (y.maxCoeff() + y.minCoeff());
  result.amplitude = 0.5 * (y.maxCoeff() - y.minCoeff());
  const double floor = options.amplitude_floor > 0.0
                           ? options.amplitude_floor
                           : kDefaultFloorFraction * samples.cwiseAbs().maxCoeff();
  if (result.amplitude <= floor) return result;

  std::vector<Eigen::Index> crossing_index;  // the sample after each upward crossing
  std::vector<double> crossing_time;         // from the start of the analysed part
  for (Eigen::Index k = 0; k + 1 < length; ++k) {
    if (y[k] < result.level && y[k + 1] >= result.level) {
      const double fraction = (result.level - y[k]) / (y[k + 1] - y[k]);
      crossing_index.push_back(k + 1);
      crossing_time.push_back((static_cast<double>(k) + fraction) * sample_step_s);
    }
  }
  const int cycles = static_cast<int>(crossing_index.size()) - 1;
  result.cycles = std::max(0, cycles);
  if (cycles < options.min_cycles) return result;

  std::vector<double> amplitudes;
  for (int c = 0; c < cycles; ++c)
    amplitudes.push_back(CycleAmplitude(y, crossing_index[c], crossing_index[c + 1]));
  double mean = 0.0;
  for (const double a : amplitudes) mean += a / cycles;
  double spread = 0.0;
  for (const double a : amplitudes) spread = std::max(spread, std::abs(a - mean) / mean);

  result.period_s = (crossing_time.back() - crossing_time.front()) / cycles;
  result.frequency_hz = 1.0 / result.period_s;
  result.amplitude_spread = spread;
  result.amplitude_ratio_per_cycle =
      std::pow(amplitudes.back() / amplitudes.front(), 1.0 / (cycles - 1));
  if (spread <= options.amplitude_tolerance) {
    result.kind = OscillationKind::kLimitCycle;
    result.amplitude = mean;
  } else {
    result.kind = amplitudes.back() < amplitudes.front() ? OscillationKind::kDecaying
                                                         : OscillationKind::kGrowing;
    result.amplitude = amplitudes.back();
  }
  return result;
}

}  // namespace adam
