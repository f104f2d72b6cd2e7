#pragma once
// The rig's channel names, written once. A displacement sensor sits on each of the three tables
// in x, y and z (seed paper Section 2.3): its channel is "<table>.<axis>", e.g. "top.x" (the
// names of model::to_string); the twin picks the carrying table's displacement channels by this
// rule. Issue 18 adds the other kinds a lab records beside them: an accelerometer on a table and
// axis ("top.x.accel"), and a table's air temperature ("top.temperature") and relative humidity
// ("top.humidity"; fine powder's flow depends on it). Each kind has its stored SI unit and the
// unit of its log column ("top.x_mm", "top.x.accel_m_s2", "top.temperature_c",
// "top.humidity_percent", daq/channel.hpp).
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::model {

enum class Quantity : unsigned char {
  displacement,  ///< stored in m; log column in mm
  acceleration,  ///< stored in m/s^2; log column in m/s^2
  temperature,   ///< stored in degrees Celsius (an SI derived unit; kelvin would cost the log's
                 ///< exact decimal round trip for nothing a lab reads); log column in degC
  humidity,      ///< relative humidity stored as a fraction (1); log column in percent
};

/// A channel: table, kind and, for displacement and acceleration, the axis (x for the others).
struct ChannelKind {
  Table table = Table::top;
  Axis axis = Axis::x;
  Quantity quantity = Quantity::displacement;
  friend constexpr bool operator==(const ChannelKind&, const ChannelKind&) = default;
};

/// Whether the kind has an axis and vibrates (displacement, acceleration).
[[nodiscard]] constexpr bool has_axis(Quantity q) noexcept {
  return q == Quantity::displacement || q == Quantity::acceleration;
}

/// "top.x" (a displacement channel).
[[nodiscard]] std::string channel_name(Table inTable, Axis inAxis);
/// "top.x", "top.x.accel", "top.temperature", "top.humidity".
[[nodiscard]] std::string channel_name(const ChannelKind& inKind);
/// "top.x" -> (top, x): displacement channels only; std::nullopt for anything else.
[[nodiscard]] std::optional<std::pair<Table, Axis>> parse_channel_name(std::string_view inName) noexcept;
/// Any kind's name -> its kind; std::nullopt for anything else.
[[nodiscard]] std::optional<ChannelKind> parse_channel_kind(std::string_view inName) noexcept;

/// The stored SI unit as written in names and attributes: "m", "m/s^2", "degC", "1".
[[nodiscard]] std::string_view stored_unit(Quantity q) noexcept;
/// The stored unit as a name suffix ("m", "m_s2", "c", "fraction"): "top.x_m", "top.humidity_fraction".
[[nodiscard]] std::string_view stored_unit_suffix(Quantity q) noexcept;
/// The log column's unit suffix ("mm", "m_s2", "c", "percent").
[[nodiscard]] std::string_view log_unit_suffix(Quantity q) noexcept;
/// The log unit's power of ten in the stored unit: stored = logged x 10^e (-3, 0, 0, -2).
[[nodiscard]] int log_unit_exponent(Quantity q) noexcept;

}  // namespace rigtwin::model
