#pragma once
// A sensor channel: one axis of one table for displacement (seed paper Section 2.3: sensors on
// each of the three tables, in x, y and z) and acceleration, or one table for air temperature and
// relative humidity (issue 18; the naming rule is model/channel_name.hpp). Named "top.x",
// "top.x.accel", "top.temperature", "top.humidity"; the log column adds the log unit
// ("top.x_mm", "top.x.accel_m_s2", "top.temperature_c", "top.humidity_percent"), and values are
// stored in the SI unit (m, m/s^2, degC, fraction: model::stored_unit).
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "rigtwin/model/channel_name.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

using Quantity = model::Quantity;

struct Channel {
  model::Table table = model::Table::top;
  model::Axis axis = model::Axis::x;  ///< x for temperature and humidity
  Quantity quantity = Quantity::displacement;

  /// A stable index for arrays, kind-major: displacement 0..8 (table-major: top.x, top.y, top.z,
  /// middle.x, ...), acceleration 9..17, temperature 18..20, humidity 21..23.
  [[nodiscard]] constexpr int index() const noexcept {
    const int t = static_cast<int>(table), a = static_cast<int>(axis);
    switch (quantity) {
      case Quantity::displacement: return t * 3 + a;
      case Quantity::acceleration: return 9 + t * 3 + a;
      case Quantity::temperature: return 18 + t;
      case Quantity::humidity: return 21 + t;
    }
    return 0;
  }
  [[nodiscard]] std::string name() const;        ///< "top.x", "top.x.accel", "top.temperature"
  [[nodiscard]] std::string csv_column() const;  ///< "top.x_mm", "top.x.accel_m_s2", "top.temperature_c"
  /// Stored value = logged value x 10^log_unit_exponent() (mm -> m: -3; percent -> 1: -2).
  [[nodiscard]] int log_unit_exponent() const noexcept { return model::log_unit_exponent(quantity); }
  /// Displacement or acceleration: a channel whose sine fit is a vibration.
  [[nodiscard]] bool vibrates() const noexcept { return model::has_axis(quantity); }
  friend constexpr bool operator==(const Channel&, const Channel&) = default;
};

/// The nine displacement channels (what `table=all` of the virtual rig records).
inline constexpr int kChannelCount = 9;
/// Every channel of every kind: the range of Channel::index().
inline constexpr int kChannelIndexCount = 24;

/// The nine displacement channels in index order.
[[nodiscard]] std::array<Channel, kChannelCount> all_channels() noexcept;
[[nodiscard]] Channel channel_from_index(int index) noexcept;  ///< index in [0, 24)

/// Any kind's name ("top.x", "top.x.accel", "top.humidity") -> Channel; std::nullopt otherwise.
[[nodiscard]] std::optional<Channel> parse_channel(std::string_view name) noexcept;
/// A log column ("top.x_mm", "top.x.accel_m_s2", "top.temperature_c", "top.humidity_percent")
/// -> Channel; std::nullopt for anything else (also for a name without its unit).
[[nodiscard]] std::optional<Channel> parse_csv_column(std::string_view column) noexcept;

}  // namespace rigtwin::daq
