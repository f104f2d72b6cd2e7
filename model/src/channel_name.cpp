// See channel_name.hpp.
#include "rigtwin/model/channel_name.hpp"

namespace rigtwin::model {

std::string channel_name(Table table, Axis axis) {
  std::string s{to_string(table)};
  s += '.';
  s += to_string(axis);
  return s;
}

std::optional<std::pair<Table, Axis>> parse_channel_name(std::string_view name) noexcept {
  const auto dot = name.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::optional<Table> table = parse_table(name.substr(0, dot));
  const std::optional<Axis> axis = parse_axis(name.substr(dot + 1));
  if (!table || !axis) return std::nullopt;
  return std::make_pair(*table, *axis);
}

}  // namespace rigtwin::model
