#pragma once
// Eccentric setting -> vibration amplitude. The rig's motors set amplitude by the position of a
// built-in eccentric block (seed paper Section 2.1, 2.3). Two ways to know the amplitude:
//  - a per-rig calibration table, setting -> amplitude per axis at a reference load, measured
//    with the displacement sensors and interpolated linearly between settings;
//  - the physical estimate of a freely suspended table well above its suspension's natural
//    frequency: A ~= m e / M (exciter mass m at eccentricity e, total moving mass M), with the
//    exciter force F = m e omega^2.
#include <array>
#include <span>
#include <vector>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::model {

struct EccentricPoint {
  double setting = 0.0;                  ///< dial setting, dimensionless (e.g. 0..100 %)
  std::array<double, 3> amplitude_m{};  ///< measured amplitude per axis x, y, z (m)
};

class EccentricCalibration {
 public:
  EccentricCalibration() = default;
  /// Points in any order; settings must be distinct and finite, amplitudes >= 0.
  /// Throws rigtwin::InputError naming the offending point.
  EccentricCalibration(std::vector<EccentricPoint> points, double reference_load_kg);

  /// Linear interpolation in the setting; outside the table's range throws InputError
  /// (extrapolating an eccentric calibration is a guess, not a measurement).
  [[nodiscard]] double amplitude_m(double setting, Axis axis) const;
  [[nodiscard]] std::span<const EccentricPoint> points() const noexcept { return mPoints; }
  [[nodiscard]] double reference_load_kg() const noexcept { return mReferenceLoad_kg; }
  [[nodiscard]] bool empty() const noexcept { return mPoints.empty(); }

 private:
  std::vector<EccentricPoint> mPoints;  // sorted by setting
  double mReferenceLoad_kg = 0.0;
};

/// One measured amplitude at a setting on one axis (from the DAQ sine fit).
struct EccentricMeasurement {
  double setting = 0.0;
  Axis axis = Axis::x;
  double amplitude_m = 0.0;
};

/// Builds a calibration table from repeated measurements: the mean amplitude per (setting, axis).
/// Every setting must have each axis measured at least once. Throws InputError otherwise.
[[nodiscard]] EccentricCalibration fit_eccentric_calibration(
    std::span<const EccentricMeasurement> measurements, double reference_load_kg);

/// A ~= m e / M (m), for a table well above its suspension's natural frequency.
[[nodiscard]] double exciter_amplitude_m(double eccentric_mass_kg, double eccentricity_m,
                                         double moving_mass_kg);
/// F = m e omega^2 (N), omega = 2 pi f.
[[nodiscard]] double exciter_force_n(double eccentric_mass_kg, double eccentricity_m,
                                     double frequency_hz);

}  // namespace rigtwin::model
