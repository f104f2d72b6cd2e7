#pragma once
// IEEE Std 1057 sine fits (reference-physics.md "Sine fitting") of S(t) = A sin(2 pi f t + phi) + C,
// with phi referred to t = 0 of the time axis passed in (the log's or run's time_s = 0).
//  - three-parameter fit (f known): linear least squares on [sin, cos, 1];
//  - four-parameter fit: Gauss-Newton on (a, b, C, omega) from an interpolated-FFT start value,
//    with step halving; where Gauss-Newton does not converge, a fallback minimises the
//    concentrated three-parameter cost over f (grid over +-1.5 bins, then Brent's method).
// Both work on the raw, possibly non-uniform time stamps. Non-finite samples are skipped.
// Outliers: after each fit, samples whose residual exceeds k x 1.4826 MAD are left out and the
// fit is repeated (from the full-data residuals, so a sample can come back) until the set is
// stable. Standard uncertainties come from the least-squares covariance s^2 (J^T J)^-1 with
// s^2 = SSR / (n - p), propagated to (A, f, phi, C).
#include <cstddef>
#include <span>
#include <string_view>

namespace rigtwin::daq {

enum class SineFitMethod {
  three_parameter,     ///< frequency given, linear fit only
  gauss_newton,        ///< four-parameter fit, Gauss-Newton converged from the FFT start
  concentrated_search  ///< four-parameter fit, Gauss-Newton failed: 1-D search over f (Brent)
};
[[nodiscard]] std::string_view to_string(SineFitMethod method) noexcept;

struct SineFitOptions {
  double outlier_k_sigma = 4.5;     ///< reject |residual| > k 1.4826 MAD; <= 0 turns rejection off
  int max_robust_passes = 6;        ///< fits with a re-chosen inlier set, at most
  int max_iterations = 40;          ///< Gauss-Newton iterations per fit
  double initial_frequency_hz = 0;  ///< > 0: start here instead of the interpolated FFT
  double min_cycles = 2.0;          ///< fewer cycles in the record -> low_confidence
};

struct SineFitResult {
  double amplitude_m = 0.0;  ///< A >= 0 (units of y; metres for displacement)
  double frequency_hz = 0.0;
  double phase_rad = 0.0;  ///< phi in (-pi, pi], at t = 0
  double offset_m = 0.0;   ///< C
  double residual_rms_m = 0.0;  ///< sqrt(SSR / n) over the samples used
  // Standard uncertainties (1 sigma) from the least-squares covariance.
  double amplitude_u_m = 0.0;
  double frequency_u_hz = 0.0;  ///< 0 for the three-parameter fit (f given)
  double phase_u_rad = 0.0;
  double offset_u_m = 0.0;

  double initial_frequency_hz = 0.0;  ///< the start value (FFT estimate or given)
  bool converged = false;
  int iterations = 0;      ///< Gauss-Newton iterations (or cost evaluations of the search) in the last pass
  int robust_passes = 0;   ///< fits run by the outlier loop
  SineFitMethod method = SineFitMethod::gauss_newton;
  std::size_t samples_used = 0;
  std::size_t samples_missing = 0;   ///< non-finite t or y, skipped
  std::size_t samples_rejected = 0;  ///< outliers left out
  double cycles = 0.0;               ///< f x time span of the samples used
  bool low_confidence = false;       ///< fewer than min_cycles cycles, or not converged
};

/// Four-parameter fit. Throws rigtwin::InputError if t_s and y differ in length, fewer than 8
/// samples are finite, or the finite time stamps do not increase.
[[nodiscard]] SineFitResult fit_sine_4param(std::span<const double> t_s, std::span<const double> y,
                                            const SineFitOptions& options = {});

/// Three-parameter fit at a known frequency (> 0). Throws as fit_sine_4param.
[[nodiscard]] SineFitResult fit_sine_3param(std::span<const double> t_s, std::span<const double> y,
                                            double frequency_hz, const SineFitOptions& options = {});

/// Wraps an angle into (-pi, pi].
[[nodiscard]] double wrap_phase(double phase_rad) noexcept;

}  // namespace rigtwin::daq
