#include "engine/spectral.h"

#include <cmath>
#include <complex>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/FFT>

namespace adam {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> PeriodicHann(int length) {
  std::vector<double> window(static_cast<std::size_t>(length));
  for (int n = 0; n < length; ++n) {
    window[static_cast<std::size_t>(n)] = 0.5 * (1 - std::cos(2 * kPi * n / length));
  }
  return window;
}

// Welch's correlation between periodograms of segments shifted by half a window.
double HalfOverlapCorrelation(const std::vector<double>& window) {
  const std::size_t half = window.size() / 2;
  double lagged = 0, power = 0;
  for (std::size_t n = 0; n < window.size(); ++n) {
    power += window[n] * window[n];
    if (n + half < window.size()) lagged += window[n] * window[n + half];
  }
  return (lagged * lagged) / (power * power);
}

void CheckWelchArguments(std::size_t num_samples, double dt_s, int segment_length) {
  std::ostringstream message;
  message << "WelchPsd: ";
  if (!(dt_s > 0) || !std::isfinite(dt_s)) {
    message << "dt_s must be finite and > 0; found " << dt_s;
  } else if (segment_length < 2 || segment_length % 2 != 0) {
    message << "segment_length must be even and >= 2; found " << segment_length;
  } else if (num_samples < static_cast<std::size_t>(segment_length)) {
    message << "the record has " << num_samples << " samples, fewer than segment_length "
            << segment_length;
  } else {
    return;
  }
  throw std::invalid_argument(message.str());
}

}  // namespace

PowerSpectrum WelchPsd(const std::vector<double>& record, double dt_s, int segment_length) {
  CheckWelchArguments(record.size(), dt_s, segment_length);
  const auto length = static_cast<std::size_t>(segment_length);
  const std::size_t step = length / 2;
  const std::size_t num_bins = length / 2 + 1;
  const std::vector<double> window = PeriodicHann(segment_length);
  const double window_power = std::inner_product(window.begin(), window.end(), window.begin(), 0.0);

  PowerSpectrum spectrum;
  spectrum.num_segments = static_cast<int>(1 + (record.size() - length) / step);
  spectrum.psd.assign(num_bins, 0.0);
  Eigen::FFT<double> fft;
  std::vector<double> segment(length);
  std::vector<std::complex<double>> transform;
  for (int s = 0; s < spectrum.num_segments; ++s) {
    const auto first = record.begin() + static_cast<std::ptrdiff_t>(s * step);
    const double mean = std::accumulate(first, first + segment_length, 0.0) / segment_length;
    for (std::size_t n = 0; n < length; ++n) segment[n] = window[n] * (first[n] - mean);
    fft.fwd(transform, segment);
    for (std::size_t k = 0; k < num_bins; ++k) spectrum.psd[k] += std::norm(transform[k]);
  }

  const double two_sided_scale = dt_s / (2 * kPi * window_power * spectrum.num_segments);
  const double bin_rad_s = 2 * kPi / (segment_length * dt_s);
  for (std::size_t k = 0; k < num_bins; ++k) {
    const bool interior = k > 0 && k < num_bins - 1;
    spectrum.psd[k] *= (interior ? 2.0 : 1.0) * two_sided_scale;
    spectrum.omega_rad_s.push_back(static_cast<double>(k) * bin_rad_s);
    spectrum.freq_hz.push_back(static_cast<double>(k) / (segment_length * dt_s));
  }
  const double k_segments = spectrum.num_segments;
  spectrum.normalised_standard_error =
      std::sqrt(k_segments + 2 * (k_segments - 1) * HalfOverlapCorrelation(window)) / k_segments;
  return spectrum;
}

double Rms(const std::vector<double>& record) {
  if (record.empty()) throw std::invalid_argument("Rms: the record is empty");
  const double sum_of_squares =
      std::inner_product(record.begin(), record.end(), record.begin(), 0.0);
  return std::sqrt(sum_of_squares / static_cast<double>(record.size()));
}

}  // namespace adam
