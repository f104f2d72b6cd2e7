#pragma once
// What a sample source hands out: blocks of samples on an integer time base, stream events
// (gaps, reconnects, ...) and the raw lines it could not parse.
//
// Time follows openDAQ's model: an integer tick count and a tick resolution (s per tick), never a
// floating-point clock that drifts as it accumulates. t = ticks * tick_resolution_s.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/daq/channel.hpp"

namespace rigtwin::daq {

/// Default tick: one microsecond.
inline constexpr double kDefaultTickResolution_s = 1e-6;

/// Samples of several channels on one time base. Row-major: values_m[row * channels.size() + c].
/// A NaN value is a missing reading (sensor dropout, empty CSV field), not an error.
struct SampleBlock {
  std::vector<Channel> channels;
  double tick_resolution_s = kDefaultTickResolution_s;
  std::vector<std::int64_t> ticks;
  std::vector<double> values_m;  ///< displacement (m)

  [[nodiscard]] std::size_t rows() const noexcept { return ticks.size(); }
  [[nodiscard]] std::size_t width() const noexcept { return channels.size(); }
  [[nodiscard]] double value_m(std::size_t row, std::size_t column) const {
    return values_m[row * channels.size() + column];
  }
  [[nodiscard]] double time_s(std::size_t row) const {
    return static_cast<double>(ticks[row]) * tick_resolution_s;
  }
  /// Column of `channel`, or nullopt if the block does not carry it.
  [[nodiscard]] std::optional<std::size_t> column_of(const Channel& channel) const noexcept;
  /// Appends another block's rows; channels and resolution must match (throws std::logic_error).
  void append(const SampleBlock& other);
  void clear_rows() noexcept {
    ticks.clear();
    values_m.clear();
  }
};

/// A line the parser could not turn into a sample: kept raw for the quarantine table.
struct LineError {
  std::int64_t line_number = 0;  ///< 1-based line in the file or stream
  std::string raw;               ///< the line as received, without its newline
  std::string reason;            ///< e.g. "expected 4 fields, got 3 (truncated line)"
};

/// backpressure: the recorder could not write as fast as the source delivered (its queue filled;
/// reading paused), reported instead of dropping anything.
enum class EventKind { gap, reconnect, out_of_order, rate_change, dropout, backpressure };
[[nodiscard]] std::string_view to_string(EventKind kind) noexcept;
[[nodiscard]] std::optional<EventKind> parse_event_kind(std::string_view text) noexcept;

/// Something that happened to the stream rather than to one sample.
struct StreamEvent {
  std::int64_t tick = 0;  ///< where in the stream (ticks of the source's time base)
  EventKind kind = EventKind::gap;
  std::string detail;     ///< human-readable, e.g. "device vanished: Input/output error"
};

/// One read from a source: any of samples, events and bad lines; `finished` once the source has
/// nothing more to give (end of a replay, end of a virtual run, stop()).
struct ReadBatch {
  SampleBlock samples;
  std::vector<StreamEvent> events;
  std::vector<LineError> errors;
  bool finished = false;

  [[nodiscard]] bool empty() const noexcept {
    return samples.rows() == 0 && events.empty() && errors.empty();
  }
};

}  // namespace rigtwin::daq
