// Channel names: "<table>.<axis>", CSV columns "<table>.<axis>_mm".
#include "rigtwin/daq/channel.hpp"

namespace rigtwin::daq {
namespace {

constexpr std::array<std::string_view, 3> cTableNames{"top", "middle", "bottom"};
constexpr std::array<std::string_view, 3> cAxisNames{"x", "y", "z"};

}  // namespace

std::string Channel::name() const {
  std::string s{cTableNames[static_cast<std::size_t>(table)]};
  s += '.';
  s += cAxisNames[static_cast<std::size_t>(axis)];
  return s;
}

std::string Channel::csv_column() const { return name() + "_mm"; }

std::array<Channel, kChannelCount> all_channels() noexcept {
  std::array<Channel, kChannelCount> all{};
  for (int i = 0; i < kChannelCount; ++i) all[static_cast<std::size_t>(i)] = channel_from_index(i);
  return all;
}

Channel channel_from_index(int index) noexcept {
  return Channel{static_cast<model::Table>(index / 3), static_cast<model::Axis>(index % 3)};
}

std::optional<Channel> parse_channel(std::string_view name) noexcept {
  const auto dot = name.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::string_view table = name.substr(0, dot);
  const std::string_view axis = name.substr(dot + 1);
  for (std::size_t t = 0; t < cTableNames.size(); ++t) {
    if (table != cTableNames[t]) continue;
    for (std::size_t a = 0; a < cAxisNames.size(); ++a) {
      if (axis == cAxisNames[a]) return Channel{static_cast<model::Table>(t), static_cast<model::Axis>(a)};
    }
  }
  return std::nullopt;
}

std::optional<Channel> parse_csv_column(std::string_view column) noexcept {
  constexpr std::string_view cSuffix = "_mm";
  if (column.size() <= cSuffix.size() || column.substr(column.size() - cSuffix.size()) != cSuffix) {
    return std::nullopt;
  }
  return parse_channel(column.substr(0, column.size() - cSuffix.size()));
}

}  // namespace rigtwin::daq
