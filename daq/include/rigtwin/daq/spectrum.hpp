#pragma once
// Interpolated-FFT estimate of a record's dominant sine: the initial guess for the IEEE 1057
// four-parameter fit (reference-physics.md "Sine fitting").
//
// Non-uniform sampling and missing samples (NaN/inf) are handled by *resampling*: the finite
// samples are linearly interpolated onto a uniform grid at their median interval before the FFT.
// That is enough for a start value; the least-squares fits themselves use the raw time stamps.
#include <cstddef>
#include <span>
#include <vector>

namespace rigtwin::daq {

/// A record on a uniform time grid: value i is at t0_s + i * dt_s.
struct UniformSeries {
  double t0_s = 0.0;
  double dt_s = 0.0;
  std::vector<double> values;
  bool resampled = false;  ///< true if the input was non-uniform or had gaps and was interpolated
};

/// Finite samples of (t_s, y) on a uniform grid. Throws rigtwin::InputError if t_s and y differ
/// in length, fewer than 4 samples are finite, or the finite time stamps do not increase.
[[nodiscard]] UniformSeries make_uniform(std::span<const double> t_s, std::span<const double> y);

/// The strongest spectral line of a record (mean and linear trend removed, Hann window).
struct SpectralPeak {
  double frequency_hz = 0.0;
  double amplitude = 0.0;     ///< in the units of y, scalloping-corrected
  double bin_width_hz = 0.0;  ///< 1 / (FFT length x dt)
  std::size_t bin = 0;        ///< peak bin k
  double bin_offset = 0.0;    ///< interpolated offset delta in [-0.5, 0.5], f = (k + delta) bin
  std::size_t fft_size = 0;
  bool resampled = false;
};

/// Hann window + interpolation between the peak bin and its larger neighbour (Grandke 1983,
/// exact for a pure tone with the periodic Hann window: alpha = |X[k±1]|/|X[k]|,
/// delta = ±(2 alpha - 1)/(alpha + 1)). The FFT length is the largest 2^a 3^b 5^c (a >= 2) that
/// fits the record, so Eigen's kissfft runs fast. Throws rigtwin::InputError as make_uniform,
/// or if the record is shorter than 8 samples.
[[nodiscard]] SpectralPeak estimate_spectral_peak(std::span<const double> t_s,
                                                  std::span<const double> y);
[[nodiscard]] SpectralPeak estimate_spectral_peak(const UniformSeries& series);

/// Largest n = 2^a 3^b 5^c with a >= 2 and n <= limit (limit >= 4).
[[nodiscard]] std::size_t fast_fft_size(std::size_t limit) noexcept;

}  // namespace rigtwin::daq
