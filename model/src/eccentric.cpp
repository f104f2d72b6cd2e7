// Eccentric setting -> amplitude: calibration table, its fit from measurements, and the
// free-table estimate A ~= m e / M (see eccentric.hpp).
#include "rigtwin/model/eccentric.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "input_checks.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::model {

using detail::format_number;
using detail::require_finite;
using detail::require_non_negative;
using detail::require_positive;

namespace {
std::string num(double v) { return format_number(v); }
}  // namespace

EccentricCalibration::EccentricCalibration(std::vector<EccentricPoint> points, double reference_load_kg)
    : mPoints(std::move(points)), mReferenceLoad_kg(reference_load_kg) {
  require_non_negative(reference_load_kg, "reference_load_kg");
  if (mPoints.empty()) throw InputError("points", "expected at least 1 calibration point, got 0");
  for (std::size_t i = 0; i < mPoints.size(); ++i) {
    const std::string where = "points[" + std::to_string(i) + "]";
    require_finite(mPoints[i].setting, where + ".setting");
    for (Axis a : kAxes) {
      require_non_negative(mPoints[i].amplitude_m[static_cast<std::size_t>(a)],
                           where + ".amplitude_m." + std::string(to_string(a)));
    }
  }
  std::stable_sort(mPoints.begin(), mPoints.end(),
                   [](const EccentricPoint& l, const EccentricPoint& r) { return l.setting < r.setting; });
  for (std::size_t i = 1; i < mPoints.size(); ++i) {
    if (mPoints[i].setting == mPoints[i - 1].setting) {
      throw InputError("points", "settings must be distinct, " + num(mPoints[i].setting) + " appears twice");
    }
  }
}

double EccentricCalibration::amplitude_m(double setting, Axis axis) const {
  if (mPoints.empty()) throw InputError("eccentric_calibration", "the calibration table is empty");
  const double lo = mPoints.front().setting;
  const double hi = mPoints.back().setting;
  if (!std::isfinite(setting) || setting < lo || setting > hi) {
    throw InputError("setting", "expected a setting within the calibrated range [" + num(lo) + ", " +
                                    num(hi) + "], got " + num(setting));
  }
  const auto ax = static_cast<std::size_t>(axis);
  // First point with setting >= the query; linear between it and its predecessor.
  const auto it = std::lower_bound(mPoints.begin(), mPoints.end(), setting,
                                   [](const EccentricPoint& p, double s) { return p.setting < s; });
  if (it->setting == setting || it == mPoints.begin()) return it->amplitude_m[ax];
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = (setting - a.setting) / (b.setting - a.setting);
  return a.amplitude_m[ax] + w * (b.amplitude_m[ax] - a.amplitude_m[ax]);
}

EccentricCalibration fit_eccentric_calibration(std::span<const EccentricMeasurement> measurements,
                                               double reference_load_kg) {
  if (measurements.empty()) throw InputError("measurements", "expected at least 1 measurement, got 0");
  struct Acc {
    std::array<double, 3> sum{};
    std::array<std::size_t, 3> n{};
  };
  std::map<double, Acc> by_setting;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const auto& m = measurements[i];
    const std::string where = "measurements[" + std::to_string(i) + "]";
    require_finite(m.setting, where + ".setting");
    require_non_negative(m.amplitude_m, where + ".amplitude_m");
    auto& acc = by_setting[m.setting];
    const auto ax = static_cast<std::size_t>(m.axis);
    acc.sum[ax] += m.amplitude_m;
    ++acc.n[ax];
  }
  std::vector<EccentricPoint> points;
  points.reserve(by_setting.size());
  for (const auto& [setting, acc] : by_setting) {
    EccentricPoint p{setting, {}};
    for (Axis a : kAxes) {
      const auto ax = static_cast<std::size_t>(a);
      if (acc.n[ax] == 0) {
        throw InputError("measurements", "setting " + num(setting) + " has no measurement on axis " +
                                             std::string(to_string(a)));
      }
      p.amplitude_m[ax] = acc.sum[ax] / static_cast<double>(acc.n[ax]);
    }
    points.push_back(p);
  }
  return EccentricCalibration(std::move(points), reference_load_kg);
}

// Force balance of a free table driven far above its suspension's natural frequency: the
// table and the eccentric move about their common centre of mass, so M A = m e.
double exciter_amplitude_m(double eccentric_mass_kg, double eccentricity_m, double moving_mass_kg) {
  require_positive(eccentric_mass_kg, "eccentric_mass_kg");
  require_positive(eccentricity_m, "eccentricity_m");
  require_positive(moving_mass_kg, "moving_mass_kg");
  return eccentric_mass_kg * eccentricity_m / moving_mass_kg;
}

double exciter_force_n(double eccentric_mass_kg, double eccentricity_m, double frequency_hz) {
  require_positive(eccentric_mass_kg, "eccentric_mass_kg");
  require_positive(eccentricity_m, "eccentricity_m");
  require_non_negative(frequency_hz, "frequency_hz");
  const double w = 2.0 * kPi * frequency_hz;
  return eccentric_mass_kg * eccentricity_m * w * w;
}

}  // namespace rigtwin::model
