#pragma once
// The displacement log and stream format (docs/daq-format.md): CSV, UTF-8,
//   # rig: bench-rig-1                 optional "# key: value" metadata lines
//   # sample_rate_hz: 5000
//   time_s,top.x_mm,top.y_mm,top.z_mm   header: time_s then any subset of the nine channels
//   0.000000,0.0123,-0.4,0.0001         one row per sample; an empty field is a missing reading
// The same lines arrive over serial and TCP, so one streaming parser serves replay, serial and TCP.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rigtwin/daq/sample.hpp"
#include "rigtwin/daq/timing_monitor.hpp"

namespace rigtwin::daq {

/// The "# key: value" lines, in order of appearance.
struct LogMetadata {
  std::vector<std::pair<std::string, std::string>> entries;
  [[nodiscard]] std::optional<std::string> get(std::string_view key) const;
  void set(std::string key, std::string value);  ///< replaces an existing key
};

/// Longest line accepted; longer input is garbage (or a missing newline) and is quarantined.
inline constexpr std::size_t kMaxLineLength = 4096;

/// Streaming parser: feed it one line at a time (without the newline; a trailing '\r' is
/// dropped). Rows become samples in `out.samples`; bad rows become LineErrors; timing oddities
/// become events. A bad header is not recoverable and throws rigtwin::InputError naming
/// "source:line" and the column.
class LogLineParser {
 public:
  /// @param inSourceName file name or URI, for error messages
  explicit LogLineParser(std::string inSourceName,
                         double inTickResolution_s = kDefaultTickResolution_s);

  void feed(std::string_view inLine, ReadBatch& out);
  /// End of input: flushes pending timing events.
  void finish(ReadBatch& out);
  /// The connection dropped and came back: a repeated header is accepted, the next interval is
  /// judged as a possible gap, and a partial first line is expected.
  void note_reconnect() noexcept { mTiming.note_discontinuity(); }

  [[nodiscard]] bool has_header() const noexcept { return !mChannels.empty(); }
  [[nodiscard]] const std::vector<Channel>& channels() const noexcept { return mChannels; }
  [[nodiscard]] const LogMetadata& metadata() const noexcept { return mMetadata; }
  [[nodiscard]] double tick_resolution_s() const noexcept { return mResolution_s; }
  [[nodiscard]] std::int64_t line_number() const noexcept { return mLineNumber; }
  [[nodiscard]] std::int64_t sample_count() const noexcept { return mSamples; }

  /// time_s -> ticks, rounding to the nearest tick. Throws nothing; the caller checks finiteness.
  [[nodiscard]] static std::int64_t to_ticks(double inTime_s, double inResolution_s) noexcept;

 private:
  void parse_metadata(std::string_view inLine);
  void parse_header(std::string_view inLine);
  void parse_row(std::string_view inLine, ReadBatch& out);
  void ensure_block(ReadBatch& out) const;
  [[nodiscard]] std::string where() const;

  std::string mSource;
  double mResolution_s;
  std::int64_t mLineNumber = 0;
  std::int64_t mSamples = 0;
  std::string mHeaderLine;
  std::vector<Channel> mChannels;
  LogMetadata mMetadata;
  TimingMonitor mTiming;
  std::vector<double> mRow;  // scratch
};

/// Writes the format: metadata, header, rows. Times are written from the integer ticks (exact
/// for decimal resolutions like 1 µs), values in mm as the shortest text that LogLineParser reads
/// back to the identical metre value (decimal_unit.hpp; -0 stays -0); NaN as empty.
class LogWriter {
 public:
  LogWriter(std::ostream& out, std::vector<Channel> inChannels,
            double inTickResolution_s = kDefaultTickResolution_s);
  /// Call before the first row.
  void write_metadata(const LogMetadata& inMetadata);
  void write_header();
  void write_row(std::int64_t inTick, const double* inValues_m);  ///< channels().size() values
  void write_block(const SampleBlock& inBlock);  ///< block channels must equal the writer's
  [[nodiscard]] const std::vector<Channel>& channels() const noexcept { return mChannels; }
  [[nodiscard]] std::int64_t rows_written() const noexcept { return mRows; }

  /// "1.234500" for 1234500 ticks at 1 µs; general resolutions fall back to shortest double.
  [[nodiscard]] static std::string format_time(std::int64_t inTick, double inResolution_s);

 private:
  std::ostream& mOut;
  std::vector<Channel> mChannels;
  double mResolution_s;
  int mDecimals = -1;  // digits after the point when the resolution is 10^-k, else -1
  bool mHeaderWritten = false;
  std::int64_t mRows = 0;
  std::string mLine;  // scratch
};

/// Splits on ',' without allocating; fields keep surrounding spaces.
void split_fields(std::string_view inLine, char inSeparator, std::vector<std::string_view>& outFields);
/// Strict double parse of a trimmed field; nullopt on anything but a complete number.
[[nodiscard]] std::optional<double> parse_double(std::string_view inText) noexcept;
[[nodiscard]] std::string_view trim(std::string_view inText) noexcept;

}  // namespace rigtwin::daq
