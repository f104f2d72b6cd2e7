#include "rigtwin/daq/vibration_estimate.hpp"

#include <cmath>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {

VibrationEstimate estimate_vibration(std::span<const double> t_s, std::span<const double> y,
                                     const VibrationEstimateOptions& options) {
  if (t_s.size() != y.size()) {
    throw InputError("vibration estimate", "time and value arrays differ in length (" +
                                               std::to_string(t_s.size()) + " vs " +
                                               std::to_string(y.size()) + ")");
  }
  VibrationEstimate e;
  if (options.find_steady_window) {
    e.window = find_steady_window(t_s, y, 0.0, options.steady);
  } else {
    // The whole record: from the first to the last sample with a finite time stamp.
    std::size_t first = 0, last = t_s.size();
    while (first < last && !std::isfinite(t_s[first])) ++first;
    while (last > first && !std::isfinite(t_s[last - 1])) --last;
    if (first == last) throw InputError("vibration estimate", "no finite time stamps");
    e.window.begin = first;
    e.window.end = last;
    e.window.start_s = t_s[first];
    e.window.end_s = t_s[last - 1];
    e.window.reason = "steady-window search off";
  }
  const std::size_t n = e.window.end - e.window.begin;
  e.fit = fit_sine_4param(t_s.subspan(e.window.begin, n), y.subspan(e.window.begin, n), options.fit);
  return e;
}

std::vector<TrackedEstimate> track_vibration(std::span<const double> t_s, std::span<const double> y,
                                             double window_s, const SineFitOptions& options) {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    throw InputError("--window-s", "must be finite and > 0, got " + std::to_string(window_s));
  }
  if (t_s.size() != y.size()) {
    throw InputError("vibration track", "time and value arrays differ in length");
  }
  std::vector<TrackedEstimate> out;
  std::size_t i = 0;
  while (i < t_s.size() && !std::isfinite(t_s[i])) ++i;
  if (i == t_s.size()) return out;
  const double t0 = t_s[i];
  double t_last = t0;
  for (std::size_t k = i; k < t_s.size(); ++k) {
    if (std::isfinite(t_s[k])) t_last = std::max(t_last, t_s[k]);
  }
  for (int w = 0;; ++w) {
    const double start = t0 + w * window_s;
    const double end = start + window_s;
    if (start > t_last || (end > t_last && t_last - start < 0.5 * window_s)) break;
    std::size_t j = i;
    while (j < t_s.size() && !(t_s[j] >= end)) ++j;
    TrackedEstimate te;
    te.start_s = start;
    te.end_s = end;
    try {
      te.fit = fit_sine_4param(t_s.subspan(i, j - i), y.subspan(i, j - i), options);
      te.ok = true;
    } catch (const InputError& err) {
      te.error = err.what();
    }
    out.push_back(std::move(te));
    i = j;
  }
  return out;
}

MotorComparison compare_with_motor(const SineFitResult& measured, double inverter_frequency_hz,
                                   const model::MotorModel& motor) {
  if (!std::isfinite(inverter_frequency_hz) || inverter_frequency_hz <= 0.0) {
    throw InputError("inverter_frequency_hz",
                     "must be finite and > 0, got " + std::to_string(inverter_frequency_hz));
  }
  MotorComparison c;
  c.inverter_frequency_hz = inverter_frequency_hz;
  c.predicted_frequency_hz = motor.excitation_frequency_hz(inverter_frequency_hz);
  c.nameplate_frequency_hz =
      model::MotorModel{motor.rating, 0.0}.excitation_frequency_hz(inverter_frequency_hz);
  c.measured_frequency_hz = measured.frequency_hz;
  c.difference_hz = measured.frequency_hz - c.predicted_frequency_hz;
  c.difference_sigma = measured.frequency_u_hz > 0.0 ? c.difference_hz / measured.frequency_u_hz : 0.0;
  // Eq. 2 with load slip: f = (1 - s) N_e f_inv / (60 f_e)  =>  s = 1 - f / f_nameplate.
  c.implied_slip = 1.0 - measured.frequency_hz / c.nameplate_frequency_hz;
  c.implied_slip_u = measured.frequency_u_hz / c.nameplate_frequency_hz;
  return c;
}

AmplitudeComparison compare_with_calibration(const SineFitResult& measured,
                                             const model::EccentricCalibration& calibration,
                                             double setting, model::Axis axis) {
  if (calibration.empty()) {
    throw InputError("eccentric calibration", "is empty: no points to compare the amplitude with");
  }
  AmplitudeComparison c;
  c.setting = setting;
  c.predicted_amplitude_m = calibration.amplitude_m(setting, axis);
  c.measured_amplitude_m = measured.amplitude_m;
  c.difference_m = measured.amplitude_m - c.predicted_amplitude_m;
  c.relative_difference = c.predicted_amplitude_m > 0.0 ? c.difference_m / c.predicted_amplitude_m : 0.0;
  c.difference_sigma = measured.amplitude_u_m > 0.0 ? c.difference_m / measured.amplitude_u_m : 0.0;
  return c;
}

}  // namespace rigtwin::daq
