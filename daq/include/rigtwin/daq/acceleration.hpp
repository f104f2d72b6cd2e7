#pragma once
// What the channel kinds other than displacement give the analysis (issue 18).
//
// Acceleration -> displacement amplitude. An accelerometer's sine a(t) = A_a sin(w t + phi_a) + b
// is the displacement x(t) = -a(t) / w^2 of the same motion, so its four-parameter fit (the
// `daq analyze` estimator, IEEE 1057) gives x's amplitude A = A_a / w^2 and phase phi_a + pi.
// That is the double integration done in the frequency domain at the fitted line, X(w) =
// -A(w) / w^2, and the fit is its high-pass: only the line at f passes, so the sensor's bias b
// (the fit's offset) and anything slower — drift, tilt, the ramps — never reach A. Integrating
// the samples twice in time instead turns a bias into b t^2 / 2 (1 mm after 0.45 s for a bias of
// 0.01 m/s^2, a good MEMS sensor's) and needs a high-pass filter whose corner and phase error then
// enter A; here none does. The displacement's offset is unknown from acceleration (reported 0).
// u(A)^2 = (u(A_a) / w^2)^2 + (2 A_a u(w) / w^3)^2 (A_a and f are uncorrelated in the fit about
// the window's middle); u(phi) and f as fitted.
//
// Temperature and humidity are not vibrations: they are summarised (mean, sd, min, max).
#include <cstddef>
#include <span>

#include "rigtwin/daq/sine_fit.hpp"

namespace rigtwin::daq {

/// The displacement sine of an acceleration channel's fit (see above); `amplitude_m` etc. in m.
[[nodiscard]] SineFitResult displacement_from_acceleration(const SineFitResult& acceleration_fit);

struct ChannelSummary {
  double mean = 0.0, sd = 0.0, min = 0.0, max = 0.0;  ///< of the finite values, stored units
  std::size_t samples = 0;                            ///< finite values
  std::size_t missing = 0;                            ///< NaN (dropouts)
};
/// Mean, sample standard deviation, min and max of the finite values (all 0 when none).
[[nodiscard]] ChannelSummary summarize_channel(std::span<const double> values);

}  // namespace rigtwin::daq
