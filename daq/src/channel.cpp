// Channel names and log columns of every kind (model/channel_name.hpp holds the rule).
#include "rigtwin/daq/channel.hpp"

namespace rigtwin::daq {

std::string Channel::name() const { return model::channel_name(model::ChannelKind{table, axis, quantity}); }
std::string Channel::csv_column() const { return name() + "_" + std::string(model::log_unit_suffix(quantity)); }

std::array<Channel, kChannelCount> all_channels() noexcept {
  std::array<Channel, kChannelCount> all{};
  for (int i = 0; i < kChannelCount; ++i) all[static_cast<std::size_t>(i)] = channel_from_index(i);
  return all;
}

Channel channel_from_index(int index) noexcept {
  if (index < 9) return Channel{static_cast<model::Table>(index / 3), static_cast<model::Axis>(index % 3)};
  if (index < 18)
    return Channel{static_cast<model::Table>((index - 9) / 3), static_cast<model::Axis>((index - 9) % 3),
                   Quantity::acceleration};
  if (index < 21) return Channel{static_cast<model::Table>(index - 18), model::Axis::x, Quantity::temperature};
  return Channel{static_cast<model::Table>(index - 21), model::Axis::x, Quantity::humidity};
}

std::optional<Channel> parse_channel(std::string_view name) noexcept {
  const auto k = model::parse_channel_kind(name);
  if (!k) return std::nullopt;
  return Channel{k->table, k->axis, k->quantity};
}

std::optional<Channel> parse_csv_column(std::string_view column) noexcept {
  // "top.x.accel_m_s2": the unit itself has underscores, so try each kind's suffix.
  for (const Quantity q : {Quantity::displacement, Quantity::acceleration, Quantity::temperature, Quantity::humidity}) {
    const std::string suffix = "_" + std::string(model::log_unit_suffix(q));
    if (column.size() <= suffix.size() || column.substr(column.size() - suffix.size()) != suffix) continue;
    const auto c = parse_channel(column.substr(0, column.size() - suffix.size()));
    if (c && c->quantity == q) return c;
  }
  return std::nullopt;
}

}  // namespace rigtwin::daq
