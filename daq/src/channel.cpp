// Channel names: "<table>.<axis>" (model/channel_name.hpp), CSV columns "<table>.<axis>_mm".
#include "rigtwin/daq/channel.hpp"

#include "rigtwin/model/channel_name.hpp"

namespace rigtwin::daq {

std::string Channel::name() const { return model::channel_name(table, axis); }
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
  const auto parsed = model::parse_channel_name(name);
  if (!parsed) return std::nullopt;
  return Channel{parsed->first, parsed->second};
}

std::optional<Channel> parse_csv_column(std::string_view column) noexcept {
  constexpr std::string_view cSuffix = "_mm";
  if (column.size() <= cSuffix.size() || column.substr(column.size() - cSuffix.size()) != cSuffix) {
    return std::nullopt;
  }
  return parse_channel(column.substr(0, column.size() - cSuffix.size()));
}

}  // namespace rigtwin::daq
