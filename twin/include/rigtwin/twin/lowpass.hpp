#pragma once
// A zero-phase low-pass filter for the measured displacement the series drive replays
// (docs/twin.md "The measured motion"): a 4th-order Butterworth filter (two biquads, bilinear
// transform with the cut-off pre-warped) run forward and then backward over the record
// (Gustafsson, IEEE Trans. Signal Process. 44, 988 (1996); MATLAB/SciPy `filtfilt`). The two
// passes cancel each other's phase, so a component keeps its phase exactly, and the gain is the
// square of one pass':
//   G(f) = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^8),
// 1 - 2.6e-6 at fc / 5, 1/2 at fc, 3.9e-3 at 2 fc. The ends are padded with the record reflected
// through its end value (odd extension) and each pass starts in the steady state of its first
// input, so the edge transient is small and dies out within the padding.
#include <span>
#include <vector>

namespace rigtwin::twin {

/// The filtered record, same length as `y` (uniformly sampled at `sample_rate_hz`). Throws
/// TwinError(vibration) unless 0 < cutoff_hz < sample_rate_hz / 2, or if `y` holds a NaN.
[[nodiscard]] std::vector<double> zero_phase_lowpass(std::span<const double> y, double sample_rate_hz,
                                                     double cutoff_hz);

/// G(f) above: the gain of zero_phase_lowpass at frequency f (for tests and the docs' figures).
[[nodiscard]] double zero_phase_lowpass_gain(double frequency_hz, double sample_rate_hz, double cutoff_hz);

}  // namespace rigtwin::twin
