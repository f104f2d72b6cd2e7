#pragma once
// Bytes from a serial port or a socket -> lines -> samples. Chooses the CSV log parser or the
// fixed-width sensor parser from the source URI's `format=` option, keeps the tail of a line
// that has not ended yet, and quarantines a line cut off when the connection drops.
#include <string>
#include <string_view>
#include <variant>

#include "rigtwin/daq/fixed_width.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/uri.hpp"

namespace rigtwin::daq {

class LineDecoder {
 public:
  /// format=csv (default): the log format; format=fixed: the sensor spec keys of fixed_width.hpp.
  static LineDecoder from_uri(const SourceUri& inUri);
  explicit LineDecoder(LogLineParser inParser) : mParser(std::move(inParser)) {}
  explicit LineDecoder(FixedWidthParser inParser) : mParser(std::move(inParser)) {}

  /// Appends received bytes; complete lines are parsed into `out`.
  void feed_bytes(std::string_view inBytes, ReadBatch& out);
  /// The connection dropped: a partial line is quarantined ("cut off"), the next lines may be a
  /// repeated header, and the next interval is judged as a possible gap.
  void connection_lost(ReadBatch& out);
  void finish(ReadBatch& out);

  [[nodiscard]] std::vector<Channel> channels() const;
  [[nodiscard]] LogMetadata metadata() const;
  [[nodiscard]] double tick_resolution_s() const;
  [[nodiscard]] std::int64_t line_number() const;
  [[nodiscard]] std::optional<std::int64_t> last_tick() const noexcept { return mLastTick; }
  /// True for option keys this decoder understands (format and the fixed-width keys).
  [[nodiscard]] static bool is_decoder_key(std::string_view inKey) noexcept;

 private:
  void feed_line(std::string_view inLine, ReadBatch& out);
  std::variant<LogLineParser, FixedWidthParser> mParser;
  std::string mPartial;
  std::optional<std::int64_t> mLastTick;
};

}  // namespace rigtwin::daq
