#include "models/closed_loop_analysis.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/frequency_response.h"
#include "models/fitting.h"
#include "tests/models/single_loop_fcs.h"

namespace adam {
namespace {

// The gain crossover of K / (s (s + 1)(s + 2)), by bisection on w^2 (w^2 + 1)(w^2 + 4) = K^2,
// and its phase margin 180 - 90 - atan(w) - atan(w / 2).
double TextbookPhaseMarginDeg(double gain) {
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (lo + hi), w2 = w * w;
    (w2 * (w2 + 1.0) * (w2 + 4.0) < gain * gain ? lo : hi) = w;
  }
  const double w = 0.5 * (lo + hi);
  return 90.0 - (std::atan(w) + std::atan(0.5 * w)) * 180.0 / M_PI;
}

TEST(SurveyMargins, TextbookLoopMarginsAtEverySpeedAndTheRequirement) {
  for (double gain : {1.0, 2.0}) {
    const test_cases::TextbookLoop t = test_cases::MakeTextbookLoop(gain);
    const ClosedLoopBuilder builder(t.plant.structure, t.fcs);
    const MarginSurvey dut =
        SurveyMargins(t.plant, t.fit, builder, 0.0, {10.0, 20.0}, {"control.cmd", "sensors.x"},
                      LogSpacedFrequencies(0.01, 100.0, 400), MarginRequirement{});
    ASSERT_EQ(dut.points.size(), 2u);
    for (const MarginPoint& point : dut.points) {
      EXPECT_TRUE(point.closed_loop_stable);
      // One loop cut at two places in series has the same margins at both.
      for (const LoopMargins& loop : point.loops) {
        // Crossovers are refined to 1e-12 relative on the frequency.
        EXPECT_NEAR(loop.upper_gain_margin_db, 20.0 * std::log10(6.0 / gain), 1e-9);
        EXPECT_NEAR(loop.upper_frequency_rad_s, std::sqrt(2.0), 1e-9);
        EXPECT_NEAR(loop.phase_margin_deg, TextbookPhaseMarginDeg(gain), 1e-8);
        EXPECT_EQ(loop.lower_gain_margin_db, -LoopMargins::kInf);
      }
      // K = 1: 15.6 dB and 53.4 deg pass MIL-F-9490D; K = 2: 9.5 dB but 32.6 deg fail.
      EXPECT_EQ(point.meets_requirement[0], gain == 1.0);
      EXPECT_EQ(point.meets_requirement[1], gain == 1.0);
    }
  }
}

TEST(ComputeGainRootLocus, CrossesAtTheCriticalGain) {
  const test_cases::TextbookLoop t = test_cases::MakeTextbookLoop(1.0);
  const ClosedLoopBuilder builder(t.plant.structure, t.fcs);
  std::vector<double> multipliers;
  for (int i = 0; i <= 40; ++i) multipliers.push_back(0.25 * i);
  const GainRootLocus dut =
      ComputeGainRootLocus(t.plant, t.fit, builder, {0.0, 10.0}, "control.i", multipliers);
  ASSERT_EQ(dut.locus.crossings.size(), 1u);
  EXPECT_NEAR(dut.locus.crossings[0].parameter, 6.0, 1e-8);
  EXPECT_NEAR(std::abs(dut.locus.crossings[0].eigenvalue.imag()), std::sqrt(2.0), 1e-6);
  EXPECT_THROW(ComputeGainRootLocus(t.plant, t.fit, builder, {0.0, 10.0}, "control.j", multipliers),
               std::invalid_argument);
}

}  // namespace
}  // namespace adam
