#pragma once
// Power spectral density estimates of sampled records (issue 5, section 1), in adam's PSD
// convention (engine/turbulence.h): one-sided in omega [rad/s], so that the sum of psd * d_omega
// over the bins is the record's mean square less its mean (on average over the window; exactly
// for a sine on a bin). Per Hz: multiply by 2 pi.
#include <vector>

namespace adam {

struct PowerSpectrum {
  std::vector<double> omega_rad_s;  // k 2 pi / (N dt), k = 0 .. N/2
  std::vector<double> freq_hz;      // k / (N dt)
  std::vector<double> psd;          // one-sided, record unit^2 per rad/s
  int num_segments = 0;             // K, the number of averaged periodograms
  // The standard deviation of psd[k] / E[psd[k]] for a Gaussian record, 0 < k < N/2:
  // sqrt(K + 2 (K - 1) rho) / K, rho = (sum_n w_n w_(n + N/2))^2 / (sum_n w_n^2)^2 the
  // correlation of periodograms of segments that overlap by half (Welch 1967; 1/36 for the
  // Hann window, so about 1.028 / sqrt(K) for many segments). At k = 0 and N/2 the
  // periodograms are chi-square with one degree of freedom, and the error is sqrt(2) larger.
  double normalised_standard_error = 0.0;
};

// Welch's estimate: segments of segment_length N (even, >= 2) overlapping by N/2, each less its
// mean (scipy.signal.welch's default detrending) and multiplied by the periodic Hann window
// w_n = (1 - cos(2 pi n / N)) / 2; each segment's periodogram c_k |X_k|^2 dt / (2 pi sum w_n^2),
// c_k = 2 for 0 < k < N/2 (one-sided) and 1 at k = 0 and N/2, is averaged over the
// K = 1 + (M - N) / (N/2) segments that fit in the M samples (a shorter tail is dropped). FFT:
// Eigen's unsupported kissfft (any N; powers of two are fastest). Throws std::invalid_argument
// naming the argument and its value when dt_s <= 0, N is odd or < 2, or the record has fewer
// than N samples.
PowerSpectrum WelchPsd(const std::vector<double>& record, double dt_s, int segment_length);

// sqrt(mean of x^2) over the record (not less its mean). Throws std::invalid_argument for an
// empty record.
double Rms(const std::vector<double>& record);

}  // namespace adam
