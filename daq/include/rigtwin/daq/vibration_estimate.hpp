#pragma once
// One channel's vibration estimate as the twin is fed with it: find the steady window, fit the
// sine there (four-parameter IEEE 1057 fit, steady_window.hpp / sine_fit.hpp), optionally track
// the fit over consecutive windows, and compare with the motor model (seed paper Eq. 2, slip)
// and the eccentric calibration (model/eccentric.hpp).
#include <span>
#include <string>
#include <vector>

#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/daq/steady_window.hpp"
#include "rigtwin/model/eccentric.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/model/motor.hpp"

namespace rigtwin::daq {

struct VibrationEstimateOptions {
  SineFitOptions fit{};
  SteadyWindowOptions steady{};
  bool find_steady_window = true;  ///< false: fit the whole record
};

struct VibrationEstimate {
  SteadyWindow window;  ///< the samples fitted (the whole record if none was found/asked for)
  SineFitResult fit;
};

/// Steady window, then the four-parameter fit on it (started from the FFT of the window).
/// Phase is referred to t = 0 of the given time axis. Throws rigtwin::InputError for unusable
/// input (see fit_sine_4param).
[[nodiscard]] VibrationEstimate estimate_vibration(std::span<const double> t_s,
                                                   std::span<const double> y,
                                                   const VibrationEstimateOptions& options = {});

/// One window of track_vibration().
struct TrackedEstimate {
  double start_s = 0.0;  ///< window [start_s, end_s) on the input time axis
  double end_s = 0.0;
  bool ok = false;       ///< false: `error` says why this window could not be fitted
  SineFitResult fit;
  std::string error;
};

/// Four-parameter fits in consecutive windows of `window_s` from the first sample (the last,
/// partial window is kept if it is at least half as long). Windows that cannot be fitted (too
/// few samples, nothing oscillating) come back with ok = false, not an exception.
/// Throws rigtwin::InputError if window_s is not finite and > 0 or the arrays differ in length.
[[nodiscard]] std::vector<TrackedEstimate> track_vibration(std::span<const double> t_s,
                                                           std::span<const double> y, double window_s,
                                                           const SineFitOptions& options = {});

/// Measured vibration frequency against Eq. 2 at the experiment's inverter setting.
struct MotorComparison {
  double inverter_frequency_hz = 0.0;
  double predicted_frequency_hz = 0.0;  ///< motor.excitation_frequency_hz(f_inv), with its slip
  double nameplate_frequency_hz = 0.0;  ///< N_e f_inv / (60 f_e): rated slip only
  double measured_frequency_hz = 0.0;
  double difference_hz = 0.0;           ///< measured - predicted
  double difference_sigma = 0.0;        ///< difference / measured standard uncertainty (0 if u = 0)
  /// The extra load slip s that makes Eq. 2 match the measurement: 1 - f_meas / f_nameplate.
  double implied_slip = 0.0;
  double implied_slip_u = 0.0;          ///< from the frequency's standard uncertainty
};

/// Throws rigtwin::InputError("inverter_frequency_hz", ...) unless finite and > 0.
[[nodiscard]] MotorComparison compare_with_motor(const SineFitResult& measured,
                                                 double inverter_frequency_hz,
                                                 const model::MotorModel& motor);

/// Measured amplitude against the eccentric calibration at a setting on one axis.
struct AmplitudeComparison {
  double setting = 0.0;
  double predicted_amplitude_m = 0.0;
  double measured_amplitude_m = 0.0;
  double difference_m = 0.0;       ///< measured - predicted
  double relative_difference = 0.0;  ///< difference / predicted (0 if predicted = 0)
  double difference_sigma = 0.0;   ///< difference / measured standard uncertainty (0 if u = 0)
};

/// Throws rigtwin::InputError (from the calibration) outside its range or if it is empty.
[[nodiscard]] AmplitudeComparison compare_with_calibration(const SineFitResult& measured,
                                                           const model::EccentricCalibration& calibration,
                                                           double setting, model::Axis axis);

}  // namespace rigtwin::daq
