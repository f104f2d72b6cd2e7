#pragma once
// Vibration-motor speed against inverter frequency (seed paper Eq. 2), with optional slip,
// and a fit of the effective rated speed / slip from measured vibration frequencies.
#include <cstddef>
#include <span>

namespace rigtwin::model {

/// Nameplate of a vibration motor: N_e (r/min) at f_e (Hz).
struct MotorRating {
  double rated_speed_rpm = 2880.0;
  double rated_frequency_hz = 50.0;
};

/// n = (1 - s) N_e f / (60 f_e) rev/s (Eq. 2 with an extra load slip s beyond the rated one,
/// which N_e already contains). A vibration motor's unbalanced mass excites the table once per
/// revolution, so the excitation frequency in Hz equals n in rev/s.
struct MotorModel {
  MotorRating rating{};
  double slip = 0.0;  ///< extra slip under load, dimensionless, in [0, 1)

  [[nodiscard]] double speed_rev_s(double inverter_frequency_hz) const;  ///< n (r/s)
  [[nodiscard]] double speed_rpm(double inverter_frequency_hz) const;    ///< 60 n
  [[nodiscard]] double excitation_frequency_hz(double inverter_frequency_hz) const;
  /// Inverse of excitation_frequency_hz: the inverter setting that gives a vibration frequency.
  [[nodiscard]] double inverter_frequency_for_hz(double vibration_frequency_hz) const;
};

/// One calibration point: the inverter was set to `inverter_frequency_hz` and the sensors
/// measured a vibration at `measured_frequency_hz`.
struct MotorSample {
  double inverter_frequency_hz = 0.0;
  double measured_frequency_hz = 0.0;
};

/// Least-squares fit of f_meas = k f_inv (a line through the origin, as Eq. 2 is).
struct MotorFit {
  double effective_rated_speed_rpm = 0.0;  ///< k * 60 f_e: N_e that would explain the data
  double slip = 0.0;                       ///< 1 - k / k_nominal against the nameplate
  double slip_standard_uncertainty = 0.0;  ///< from the residual scatter; NaN for 1 sample (no dof)
  double residual_rms_hz = 0.0;
  std::size_t sample_count = 0;
  [[nodiscard]] MotorModel model(const MotorRating& nameplate) const { return {nameplate, slip}; }
};

/// Throws rigtwin::InputError if fewer than one sample, or a frequency is not finite and > 0.
[[nodiscard]] MotorFit fit_motor(const MotorRating& nameplate, std::span<const MotorSample> samples);

}  // namespace rigtwin::model
