#pragma once
// Sine kinematics of the rig (seed paper Eq. 1, 15, 16) and vibration intensity (Eq. 17).
// SI inside: metres, seconds, radians, hertz.
#include <array>
#include <optional>
#include <string_view>

namespace rigtwin::model {

inline constexpr double kStandardGravity_m_s2 = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;

enum class Axis { x = 0, y = 1, z = 2 };
/// The rig's three tables, from the top (paper Fig. 2: top table 7, second 6, third 5).
enum class Table { top = 0, middle = 1, bottom = 2 };

inline constexpr std::array<Axis, 3> kAxes{Axis::x, Axis::y, Axis::z};
inline constexpr std::array<Table, 3> kTables{Table::top, Table::middle, Table::bottom};

[[nodiscard]] std::string_view to_string(Axis axis) noexcept;
[[nodiscard]] std::string_view to_string(Table table) noexcept;
[[nodiscard]] std::optional<Axis> parse_axis(std::string_view text) noexcept;    // "x","y","z"
[[nodiscard]] std::optional<Table> parse_table(std::string_view text) noexcept;  // "top",...

/// S(t) = A sin(2 pi f t + phi) (Eq. 1 / 15); v = dS/dt (Eq. 16).
struct SineMotion {
  double amplitude_m = 0.0;   ///< A (m), >= 0
  double frequency_hz = 0.0;  ///< f (Hz), >= 0
  double phase_rad = 0.0;     ///< phi (rad)

  [[nodiscard]] double angular_frequency_rad_s() const noexcept;
  [[nodiscard]] double displacement_m(double t_s) const noexcept;
  [[nodiscard]] double velocity_m_s(double t_s) const noexcept;
  [[nodiscard]] double acceleration_m_s2(double t_s) const noexcept;
  [[nodiscard]] double peak_velocity_m_s() const noexcept;      ///< 2 pi f A
  [[nodiscard]] double peak_acceleration_m_s2() const noexcept;  ///< A (2 pi f)^2
  /// Gamma = A (2 pi f)^2 / g (Eq. 17), dimensionless.
  [[nodiscard]] double intensity(double g_m_s2 = kStandardGravity_m_s2) const noexcept;
};

/// Eq. 17 as a free function.
[[nodiscard]] double vibration_intensity(double amplitude_m, double frequency_hz,
                                         double g_m_s2 = kStandardGravity_m_s2) noexcept;

/// One table's motion: an independent sine per axis (x, y, z).
struct TableMotion {
  std::array<SineMotion, 3> axes{};
  [[nodiscard]] const SineMotion& axis(Axis a) const noexcept { return axes[static_cast<int>(a)]; }
  [[nodiscard]] SineMotion& axis(Axis a) noexcept { return axes[static_cast<int>(a)]; }
  [[nodiscard]] std::array<double, 3> displacement_m(double t_s) const noexcept;
  [[nodiscard]] std::array<double, 3> velocity_m_s(double t_s) const noexcept;
};

/// The whole rig: three tables, three axes each.
struct RigMotion {
  std::array<TableMotion, 3> tables{};
  [[nodiscard]] const TableMotion& table(Table t) const noexcept { return tables[static_cast<int>(t)]; }
  [[nodiscard]] TableMotion& table(Table t) noexcept { return tables[static_cast<int>(t)]; }
};

}  // namespace rigtwin::model
