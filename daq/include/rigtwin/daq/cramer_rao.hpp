#pragma once
// Cramer-Rao lower bounds for a sine in white Gaussian noise, N uniform samples at Fs
// (reference-physics.md "Sine fitting"; Kay, Fundamentals of Statistical Signal Processing I,
// Example 3.14). With eta = A^2 / (2 sigma^2):
//   var(A)   >= 2 sigma^2 / N
//   var(f)   >= 12 Fs^2 / ((2 pi)^2 eta N (N^2 - 1))
//   var(phi) >= 2 (2N - 1) / (eta N (N + 1))    (phase at the first sample, t = 0)
#include <cstddef>

namespace rigtwin::daq {

struct SineCramerRaoBound {
  double amplitude_std = 0.0;     ///< sqrt of the bound on var(A), units of A
  double frequency_std_hz = 0.0;  ///< sqrt of the bound on var(f)
  double phase_std_rad = 0.0;     ///< sqrt of the bound on var(phi)
  double offset_std = 0.0;        ///< sigma / sqrt(N) (large-N bound for the mean)
};

/// Throws rigtwin::InputError unless N >= 4 and the other arguments are finite and > 0.
[[nodiscard]] SineCramerRaoBound sine_cramer_rao_bound(std::size_t sample_count,
                                                       double sample_rate_hz, double amplitude,
                                                       double noise_sigma);

}  // namespace rigtwin::daq
