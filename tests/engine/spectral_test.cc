#include "engine/spectral.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "engine/turbulence.h"
#include "tests/error_message.h"

namespace adam {
namespace {

using testing::MessageOf;

constexpr double kPi = 3.14159265358979323846;
// FFTs of length ~1e3 of O(1) data: round-off grows like log N eps.
constexpr double kRoundOff = 1e-12;
// Statistical checks at 4 standard errors; fixed seeds make them deterministic.
constexpr double kSigmas = 4.0;

std::vector<double> Sine(double amplitude, double omega_rad_s, double dt, int samples) {
  std::vector<double> record;
  for (int n = 0; n < samples; ++n) record.push_back(amplitude * std::sin(omega_rad_s * n * dt));
  return record;
}

TEST(WelchPsd, SineOnABinPutsItsMeanSquareIntoThatBinAndItsNeighbours) {
  const int length = 1024;
  const double dt = 0.01;
  const double amplitude = 3.0;
  const int bin = 20;
  const double bin_rad_s = 2 * kPi / (length * dt);
  const PowerSpectrum dut = WelchPsd(Sine(amplitude, bin * bin_rad_s, dt, 8 * length), dt, length);

  EXPECT_EQ(dut.num_segments, 15);  // 1 + (8 N - N) / (N / 2)
  ASSERT_EQ(dut.psd.size(), static_cast<std::size_t>(length / 2 + 1));
  EXPECT_NEAR(dut.freq_hz[bin], bin / (length * dt), kRoundOff);
  EXPECT_NEAR(dut.omega_rad_s[bin], bin * bin_rad_s, kRoundOff);
  // The Hann window's transform at a bin frequency is N/2 with N/4 on either side, so with
  // X_k = A N / 4 and sum w^2 = 3 N / 8 the peak is A^2 N dt / (6 pi) and its neighbours a
  // quarter of it; the three together hold A^2 / 2, the sine's mean square.
  const double peak = amplitude * amplitude * length * dt / (6 * kPi);
  EXPECT_NEAR(dut.psd[bin] / peak, 1.0, kRoundOff);
  EXPECT_NEAR(dut.psd[bin - 1] / peak, 0.25, kRoundOff);
  EXPECT_NEAR(dut.psd[bin + 1] / peak, 0.25, kRoundOff);
  double mean_square = 0, elsewhere = 0;
  for (std::size_t k = 0; k < dut.psd.size(); ++k) {
    mean_square += dut.psd[k] * bin_rad_s;
    if (std::abs(static_cast<int>(k) - bin) > 1) elsewhere = std::max(elsewhere, dut.psd[k]);
  }
  EXPECT_NEAR(mean_square, amplitude * amplitude / 2, kRoundOff);
  EXPECT_LT(elsewhere, 1e-20 * peak);
}

TEST(WelchPsd, WhiteNoiseEstimateIsItsPsdWithTheStatedStandardError) {
  const double dt = 0.001;
  const double psd = 0.04;
  const WhiteNoise noise(2026, dt, psd);
  std::vector<double> record;
  for (std::int64_t k = 0; k < 500000; ++k) record.push_back(noise.Sample(k));
  const int length = 512;
  const PowerSpectrum dut = WelchPsd(record, dt, length);
  EXPECT_EQ(dut.num_segments, 1 + (500000 - 512) / 256);

  // Interior bins: unbiased for white noise, each with relative scatter
  // normalised_standard_error; neighbours correlate by 4/9 (Hann), which widens the
  // standard error of their mean to about sqrt(1.94 / m) of one bin's.
  double sum = 0, sum2 = 0;
  const int bins = length / 2 - 1;
  for (int k = 1; k <= bins; ++k) {
    const double ratio = dut.psd[static_cast<std::size_t>(k)] / psd;
    sum += ratio;
    sum2 += ratio * ratio;
  }
  const double mean = sum / bins;
  const double scatter = std::sqrt(sum2 / bins - mean * mean);
  EXPECT_NEAR(mean, 1.0, kSigmas * dut.normalised_standard_error * std::sqrt(1.94 / bins));
  // The scatter across 255 bins estimates the stated error to about 1 / sqrt(2 * 255 / 1.94)
  // = 6 % (fewer independent bins than bins); 25 % is 4 of those.
  EXPECT_NEAR(scatter / dut.normalised_standard_error, 1.0, 0.25);
}

TEST(WelchPsd, StandardErrorFollowsWelchsFormulaForTheHannWindow) {
  const std::vector<double> record(10000, 1.0);
  const PowerSpectrum dut = WelchPsd(record, 0.1, 256);
  EXPECT_EQ(dut.num_segments, 77);  // 1 + (10000 - 256) / 128
  // rho = 1/36 exactly for the periodic Hann window at half overlap.
  EXPECT_NEAR(dut.normalised_standard_error, std::sqrt(77 + 2 * 76 / 36.0) / 77, kRoundOff);
  // The record's constant is removed segment by segment.
  for (double value : dut.psd) EXPECT_LT(std::abs(value), 1e-25);
}

TEST(Rms, IsTheRootMeanSquare) {
  // A whole number of periods: the mean of sin^2 is 1/2 exactly (up to round-off).
  EXPECT_NEAR(Rms(Sine(2.0, 2 * kPi, 0.01, 500)), std::sqrt(2.0), kRoundOff);
  EXPECT_DOUBLE_EQ(Rms({-3.0, -3.0, -3.0}), 3.0);
  EXPECT_DOUBLE_EQ(Rms({3.0, 4.0}), std::sqrt(12.5));
}

TEST(WelchPsd, RejectsBadArguments) {
  const std::vector<double> record(100, 0.0);
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { WelchPsd(record, 0.0, 16); }),
            "WelchPsd: dt_s must be finite and > 0; found 0");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { WelchPsd(record, 0.1, 15); }),
            "WelchPsd: segment_length must be even and >= 2; found 15");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { WelchPsd(record, 0.1, 0); }),
            "WelchPsd: segment_length must be even and >= 2; found 0");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { WelchPsd(record, 0.1, 128); }),
            "WelchPsd: the record has 100 samples, fewer than segment_length 128");
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { Rms({}); }), "Rms: the record is empty");
}

}  // namespace
}  // namespace adam
