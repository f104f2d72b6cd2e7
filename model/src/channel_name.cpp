// See channel_name.hpp.
#include "rigtwin/model/channel_name.hpp"

namespace rigtwin::model {

namespace {

constexpr std::string_view cAccel = ".accel";
constexpr std::string_view cTemperature = "temperature";
constexpr std::string_view cHumidity = "humidity";

}  // namespace

std::string channel_name(Table table, Axis axis) {
  std::string s{to_string(table)};
  s += '.';
  s += to_string(axis);
  return s;
}

std::string channel_name(const ChannelKind& k) {
  switch (k.quantity) {
    case Quantity::displacement: return channel_name(k.table, k.axis);
    case Quantity::acceleration: return channel_name(k.table, k.axis) + std::string(cAccel);
    case Quantity::temperature: return std::string(to_string(k.table)) + "." + std::string(cTemperature);
    case Quantity::humidity: return std::string(to_string(k.table)) + "." + std::string(cHumidity);
  }
  return {};
}

std::optional<std::pair<Table, Axis>> parse_channel_name(std::string_view name) noexcept {
  const auto dot = name.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::optional<Table> table = parse_table(name.substr(0, dot));
  const std::optional<Axis> axis = parse_axis(name.substr(dot + 1));
  if (!table || !axis) return std::nullopt;
  return std::make_pair(*table, *axis);
}

std::optional<ChannelKind> parse_channel_kind(std::string_view name) noexcept {
  if (const auto d = parse_channel_name(name)) return ChannelKind{d->first, d->second, Quantity::displacement};
  if (name.size() > cAccel.size() && name.substr(name.size() - cAccel.size()) == cAccel) {
    if (const auto d = parse_channel_name(name.substr(0, name.size() - cAccel.size())))
      return ChannelKind{d->first, d->second, Quantity::acceleration};
    return std::nullopt;
  }
  const auto dot = name.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::optional<Table> table = parse_table(name.substr(0, dot));
  if (!table) return std::nullopt;
  const std::string_view rest = name.substr(dot + 1);
  if (rest == cTemperature) return ChannelKind{*table, Axis::x, Quantity::temperature};
  if (rest == cHumidity) return ChannelKind{*table, Axis::x, Quantity::humidity};
  return std::nullopt;
}

std::string_view stored_unit(Quantity q) noexcept {
  switch (q) {
    case Quantity::displacement: return "m";
    case Quantity::acceleration: return "m/s^2";
    case Quantity::temperature: return "degC";
    case Quantity::humidity: return "1";
  }
  return "";
}

std::string_view stored_unit_suffix(Quantity q) noexcept {
  switch (q) {
    case Quantity::displacement: return "m";
    case Quantity::acceleration: return "m_s2";
    case Quantity::temperature: return "c";
    case Quantity::humidity: return "fraction";
  }
  return "";
}

std::string_view log_unit_suffix(Quantity q) noexcept {
  switch (q) {
    case Quantity::displacement: return "mm";
    case Quantity::acceleration: return "m_s2";
    case Quantity::temperature: return "c";
    case Quantity::humidity: return "percent";
  }
  return "";
}

int log_unit_exponent(Quantity q) noexcept {
  switch (q) {
    case Quantity::displacement: return -3;
    case Quantity::humidity: return -2;
    case Quantity::acceleration:
    case Quantity::temperature: return 0;
  }
  return 0;
}

}  // namespace rigtwin::model
