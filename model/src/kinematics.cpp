// Sine kinematics (seed paper Eq. 1, 15, 16) and vibration intensity (Eq. 17).
#include "rigtwin/model/kinematics.hpp"

#include <cmath>

namespace rigtwin::model {

std::string_view to_string(Axis axis) noexcept {
  switch (axis) {
    case Axis::x: return "x";
    case Axis::y: return "y";
    case Axis::z: return "z";
  }
  return "?";
}

std::string_view to_string(Table table) noexcept {
  switch (table) {
    case Table::top: return "top";
    case Table::middle: return "middle";
    case Table::bottom: return "bottom";
  }
  return "?";
}

std::optional<Axis> parse_axis(std::string_view text) noexcept {
  for (Axis a : kAxes) {
    if (to_string(a) == text) return a;
  }
  return std::nullopt;
}

std::optional<Table> parse_table(std::string_view text) noexcept {
  for (Table t : kTables) {
    if (to_string(t) == text) return t;
  }
  return std::nullopt;
}

double SineMotion::angular_frequency_rad_s() const noexcept { return 2.0 * kPi * frequency_hz; }

double SineMotion::displacement_m(double t_s) const noexcept {
  return amplitude_m * std::sin(angular_frequency_rad_s() * t_s + phase_rad);
}

// Eq. 16: v = 2 pi f A cos(2 pi f t + phi).
double SineMotion::velocity_m_s(double t_s) const noexcept {
  const double w = angular_frequency_rad_s();
  return w * amplitude_m * std::cos(w * t_s + phase_rad);
}

double SineMotion::acceleration_m_s2(double t_s) const noexcept {
  const double w = angular_frequency_rad_s();
  return -w * w * amplitude_m * std::sin(w * t_s + phase_rad);
}

double SineMotion::peak_velocity_m_s() const noexcept { return angular_frequency_rad_s() * amplitude_m; }

double SineMotion::peak_acceleration_m_s2() const noexcept {
  const double w = angular_frequency_rad_s();
  return w * w * amplitude_m;
}

double SineMotion::intensity(double g_m_s2) const noexcept { return peak_acceleration_m_s2() / g_m_s2; }

double vibration_intensity(double amplitude_m, double frequency_hz, double g_m_s2) noexcept {
  return SineMotion{amplitude_m, frequency_hz, 0.0}.intensity(g_m_s2);
}

std::array<double, 3> TableMotion::displacement_m(double t_s) const noexcept {
  return {axes[0].displacement_m(t_s), axes[1].displacement_m(t_s), axes[2].displacement_m(t_s)};
}

std::array<double, 3> TableMotion::velocity_m_s(double t_s) const noexcept {
  return {axes[0].velocity_m_s(t_s), axes[1].velocity_m_s(t_s), axes[2].velocity_m_s(t_s)};
}

}  // namespace rigtwin::model
