// Vibration-motor speed against inverter frequency (seed paper Eq. 2) and its calibration fit.
#include "rigtwin/model/motor.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "input_checks.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::model {

namespace {

using detail::format_number;
using detail::require_non_negative;
using detail::require_positive;

void check_rating(const MotorRating& rating) {
  require_positive(rating.rated_speed_rpm, "rated_speed_rpm");
  require_positive(rating.rated_frequency_hz, "rated_frequency_hz");
}

// Eq. 2 without slip: n / f = N_e / (60 f_e), in (rev/s) per Hz.
double nominal_gain(const MotorRating& rating) {
  return rating.rated_speed_rpm / (60.0 * rating.rated_frequency_hz);
}

}  // namespace

double MotorModel::speed_rev_s(double inverter_frequency_hz) const {
  check_rating(rating);
  if (!std::isfinite(slip) || slip < 0.0 || slip >= 1.0) {
    throw InputError("slip", "expected a number in [0, 1), got " + format_number(slip));
  }
  require_non_negative(inverter_frequency_hz, "inverter_frequency_hz");
  // Eq. 2: n = N_e f / (60 f_e). N_e is the nameplate speed, which already holds the rated slip;
  // `slip` is any extra slip under the rig's load.
  return (1.0 - slip) * nominal_gain(rating) * inverter_frequency_hz;
}

double MotorModel::speed_rpm(double inverter_frequency_hz) const {
  return 60.0 * speed_rev_s(inverter_frequency_hz);
}

// One unbalanced mass per rotor: one excitation per revolution, so Hz == rev/s.
double MotorModel::excitation_frequency_hz(double inverter_frequency_hz) const {
  return speed_rev_s(inverter_frequency_hz);
}

double MotorModel::inverter_frequency_for_hz(double vibration_frequency_hz) const {
  require_non_negative(vibration_frequency_hz, "vibration_frequency_hz");
  const double gain = speed_rev_s(1.0);  // validates rating and slip
  return vibration_frequency_hz / gain;
}

MotorFit fit_motor(const MotorRating& nameplate, std::span<const MotorSample> samples) {
  check_rating(nameplate);
  if (samples.empty()) throw InputError("samples", "expected at least 1 sample, got 0");
  double sxx = 0.0;
  double sxy = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::string idx = "samples[" + std::to_string(i) + "]";
    const auto& s = samples[i];
    require_positive(s.inverter_frequency_hz, idx + ".inverter_frequency_hz");
    require_positive(s.measured_frequency_hz, idx + ".measured_frequency_hz");
    sxx += s.inverter_frequency_hz * s.inverter_frequency_hz;
    sxy += s.inverter_frequency_hz * s.measured_frequency_hz;
  }
  // Least squares through the origin (Eq. 2 has no intercept): k = sum(x y) / sum(x^2).
  const double k = sxy / sxx;
  double ssr = 0.0;
  for (const auto& s : samples) {
    const double r = s.measured_frequency_hz - k * s.inverter_frequency_hz;
    ssr += r * r;
  }
  const std::size_t n = samples.size();
  MotorFit fit;
  fit.sample_count = n;
  fit.effective_rated_speed_rpm = k * 60.0 * nameplate.rated_frequency_hz;
  const double k_nominal = nominal_gain(nameplate);
  fit.slip = 1.0 - k / k_nominal;
  fit.residual_rms_hz = std::sqrt(ssr / static_cast<double>(n));
  if (n >= 2) {
    // One fitted parameter: residual variance s^2 = SSR / (n - 1), u(k) = s / sqrt(sum x^2),
    // and u(slip) = u(k) / k_nominal (the nameplate taken as exact).
    const double s2 = ssr / static_cast<double>(n - 1);
    fit.slip_standard_uncertainty = std::sqrt(s2 / sxx) / k_nominal;
  } else {
    fit.slip_standard_uncertainty = std::numeric_limits<double>::quiet_NaN();
  }
  return fit;
}

}  // namespace rigtwin::model
