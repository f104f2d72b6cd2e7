// SampleBlock helpers and event-kind names.
#include "rigtwin/daq/sample.hpp"

#include <array>
#include <stdexcept>

namespace rigtwin::daq {
namespace {
constexpr std::array<std::string_view, 6> cEventNames{"gap", "reconnect", "out_of_order", "rate_change",
                                                      "dropout", "backpressure"};
}

std::optional<std::size_t> SampleBlock::column_of(const Channel& channel) const noexcept {
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (channels[c] == channel) return c;
  }
  return std::nullopt;
}

void SampleBlock::append(const SampleBlock& other) {
  if (other.rows() == 0) return;
  if (rows() == 0 && channels.empty()) {
    channels = other.channels;
    tick_resolution_s = other.tick_resolution_s;
  }
  if (other.channels != channels || other.tick_resolution_s != tick_resolution_s) {
    throw std::logic_error("SampleBlock::append: blocks with different channels or time base");
  }
  ticks.insert(ticks.end(), other.ticks.begin(), other.ticks.end());
  values_m.insert(values_m.end(), other.values_m.begin(), other.values_m.end());
}

std::string_view to_string(EventKind kind) noexcept { return cEventNames[static_cast<std::size_t>(kind)]; }

std::optional<EventKind> parse_event_kind(std::string_view text) noexcept {
  for (std::size_t i = 0; i < cEventNames.size(); ++i) {
    if (text == cEventNames[i]) return static_cast<EventKind>(i);
  }
  return std::nullopt;
}

}  // namespace rigtwin::daq
