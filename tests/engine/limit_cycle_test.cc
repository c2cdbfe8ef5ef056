#include "engine/limit_cycle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "tests/error_message.h"

namespace adam {
namespace {

using testing::MessageOf;

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd Sampled(const std::function<double(double)>& f, double step, int count) {
  Eigen::VectorXd y(count);
  for (int k = 0; k < count; ++k) y[k] = f(k * step);
  return y;
}

// y = 0.3 + 2 sin(2 pi 1.7 t + 0.4) sampled at 1 ms for 10 s.
TEST(AssessOscillation, SineIsALimitCycleWithItsAmplitudeFrequencyAndLevel) {
  const double f_hz = 1.7, amplitude = 2.0, level = 0.3, step = 1e-3;
  const Eigen::VectorXd y =
      Sampled([&](double t) { return level + amplitude * std::sin(2 * kPi * f_hz * t + 0.4); },
              step, 10001);
  const OscillationAssessment dut = AssessOscillation(y, step);
  EXPECT_EQ(dut.kind, OscillationKind::kLimitCycle) << dut.Describe();
  // The peak parabola through three samples errs by ~ A (w dt)^4 / 16 = 1.3e-9 A at
  // w dt = 0.011; the level is the midrange of the refined extremes' samples, good to
  // ~ A (w dt)^2 / 8 = 1.4e-5 A (unrefined), which shifts neither the period nor the amplitude
  // (both measured over whole cycles).
  EXPECT_NEAR(dut.amplitude, amplitude, 1e-8 * amplitude);
  EXPECT_NEAR(dut.frequency_hz, f_hz, 1e-9 * f_hz);
  EXPECT_NEAR(dut.period_s, 1 / f_hz, 1e-9 / f_hz);
  EXPECT_NEAR(dut.level, level, 2e-5 * amplitude);
  // 5 s analysed: 8 whole cycles between 9 upward crossings.
  EXPECT_EQ(dut.cycles, 8);
  EXPECT_LT(dut.amplitude_spread, 1e-8);
  EXPECT_NEAR(dut.amplitude_ratio_per_cycle, 1.0, 1e-8);
}

// y = e^{sigma t} sin(w t + 0.3): each cycle's amplitude is e^{sigma T} times the one before,
// up to the level (the analysed part's midrange, not 0): a level L moves a crossing by
// L / (A w), which changes with A from cycle to cycle, so the period and the ratio are measured
// to a few 1e-3 here (|L| / A ~ 0.1 over a 4 s part at |sigma| ~ 0.3).
TEST(AssessOscillation, ExponentialSinesAreDecayingOrGrowingWithTheirRatioPerCycle) {
  const double step = 1e-3, w = 2 * kPi * 2.0, period = 2 * kPi / w;
  for (const double sigma : {-0.3, 0.2}) {
    const Eigen::VectorXd y =
        Sampled([&](double t) { return std::exp(sigma * t) * std::sin(w * t + 0.3); }, step, 8001);
    const OscillationAssessment dut = AssessOscillation(y, step);
    EXPECT_EQ(dut.kind, sigma < 0 ? OscillationKind::kDecaying : OscillationKind::kGrowing)
        << dut.Describe();
    EXPECT_NEAR(dut.amplitude_ratio_per_cycle, std::exp(sigma * period), 2e-3) << dut.Describe();
    EXPECT_NEAR(dut.frequency_hz, 2.0, 5e-3) << dut.Describe();
    EXPECT_EQ(dut.cycles, 7);
    // The amplitude reported is the last cycle's: about e^{sigma t} near the record's end.
    EXPECT_NEAR(dut.amplitude, std::exp(sigma * (8.0 - period / 2)), 0.1 * dut.amplitude);
  }
}

TEST(AssessOscillation, ConstantDecayAndTooFewCyclesAreNoOscillation) {
  const double step = 0.01;
  const OscillationAssessment flat = AssessOscillation(Eigen::VectorXd::Constant(100, 4.0), step);
  EXPECT_EQ(flat.kind, OscillationKind::kNoOscillation);
  EXPECT_EQ(flat.amplitude, 0.0);
  EXPECT_EQ(flat.level, 4.0);
  const OscillationAssessment decay =
      AssessOscillation(Sampled([](double t) { return std::exp(-t); }, step, 500), step);
  EXPECT_EQ(decay.kind, OscillationKind::kNoOscillation);
  EXPECT_EQ(decay.cycles, 0);  // no crossing of the level at all
  EXPECT_EQ(decay.period_s, 0.0);
  // Upward crossings at 4, 5, 6 s in the analysed [3.25, 6.5] s: 2 whole cycles; 4 needed.
  const OscillationAssessment few =
      AssessOscillation(Sampled([](double t) { return std::sin(2 * kPi * t); }, step, 651), step);
  EXPECT_EQ(few.kind, OscillationKind::kNoOscillation);
  EXPECT_EQ(few.cycles, 2);
  EXPECT_EQ(few.frequency_hz, 0.0);
  // Below the floor: a settled state's round-off wiggle.
  const OscillationAssessment wiggle = AssessOscillation(
      Sampled([](double t) { return 1.0 + 1e-12 * std::sin(2 * kPi * t); }, step, 1001), step);
  EXPECT_EQ(wiggle.kind, OscillationKind::kNoOscillation);
  EXPECT_EQ(std::string(OscillationKindName(wiggle.kind)), "no oscillation");
}

TEST(AssessOscillation, DescribeNamesTheKindAndTheNumbers) {
  const double step = 1e-3;
  const OscillationAssessment dut = AssessOscillation(
      Sampled([](double t) { return 0.5 * std::sin(2 * kPi * 2.5 * t); }, step, 10001), step);
  EXPECT_EQ(dut.Describe().rfind("limit cycle: amplitude 0.5, 2.5 Hz over ", 0), 0u)
      << dut.Describe();
  EXPECT_TRUE(testing::Contains(dut.Describe(), " cycles (amplitude spread ")) << dut.Describe();
}

TEST(AssessOscillation, BadArgumentsThrowNamingTheField) {
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(20, 0.0, 1.0);
  const auto message = [&](const Eigen::VectorXd& samples, double step, LimitCycleOptions o) {
    return MessageOf<std::invalid_argument>([&] { AssessOscillation(samples, step, o); });
  };
  EXPECT_EQ(message(y, 0.0, {}), "AssessOscillation: sample_step_s must be > 0; found 0");
  EXPECT_EQ(message(y.head(7), 0.1, {}), "AssessOscillation: needs at least 8 samples; found 7");
  Eigen::VectorXd with_nan = y;
  with_nan[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(with_nan, 0.1, {}), "AssessOscillation: the samples contain non-finite values");
  LimitCycleOptions o;
  o.analysed_fraction = 1.5;
  EXPECT_EQ(message(y, 0.1, o),
            "AssessOscillation: analysed_fraction must be in (0, 1]; found 1.5");
  o = {};
  o.min_cycles = 1;
  EXPECT_EQ(message(y, 0.1, o), "AssessOscillation: min_cycles must be >= 2; found 1");
  o = {};
  o.amplitude_tolerance = 0.0;
  EXPECT_EQ(message(y, 0.1, o), "AssessOscillation: amplitude_tolerance must be > 0; found 0");
  o = {};
  o.amplitude_floor = -1.0;
  EXPECT_EQ(message(y, 0.1, o), "AssessOscillation: amplitude_floor must be >= 0; found -1");
}

}  // namespace
}  // namespace adam
