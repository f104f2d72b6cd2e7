#pragma once
// Line parser for the ASCII output of laser-triangulation displacement sensors: one line per
// measurement with signed fixed-width readings, e.g. a Keyence LK-G controller answering "M0"
//   M0,+01.2345,-00.0123
// or a Micro-Epsilon optoNCDT in ASCII mode, one column per head. Configured by a small spec
// (the same key=value syntax as a URI query, '&' or ';' between items):
//   fields=top.z:1,middle.z:2     channel:field index (0-based, after splitting on sep)
//   columns=top.z:3-11            or channel:character range [begin, end), 0-based
//   sep=comma|semicolon|space|tab (default comma; space splits on runs of blanks)
//   unit=mm|um|m (default mm)  scale=1 (raw reading x scale, in unit)
//   rate_hz=1000 (required)    counter=0 (field index of a sample counter, optional)
// Time: tick = sample number x (1 / rate_hz), the sample number being the counter if one is
// configured, else the count of measurement lines. Sensor error readings (all F, X or '-' after
// the sign, as "+FFFFFFF" or "XXXXXXXX") are missing values (NaN), not bad lines.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/daq/sample.hpp"
#include "rigtwin/daq/timing_monitor.hpp"

namespace rigtwin::daq {

struct FixedField {
  Channel channel;
  std::optional<std::size_t> field_index;  ///< set for fields=
  std::size_t column_begin = 0;            ///< for columns=: [begin, end), 0-based
  std::size_t column_end = 0;
};

struct FixedWidthSpec {
  std::vector<FixedField> fields;
  char separator = ',';                    ///< ' ' = runs of whitespace
  double scale = 1.0;                      ///< raw number x scale = reading in `unit`
  double unit_m = 1e-3;                    ///< metres per unit (mm)
  double sample_rate_hz = 0.0;
  std::optional<std::size_t> counter_field;
  double tick_resolution_s = kDefaultTickResolution_s;
};

/// Parses the spec items (see above). `where` names the origin for errors (e.g. the URI).
/// Throws rigtwin::InputError for an unknown key, a bad channel or index, or no rate.
[[nodiscard]] FixedWidthSpec parse_fixed_width_spec(
    const std::vector<std::pair<std::string, std::string>>& inItems, std::string_view inWhere);
[[nodiscard]] FixedWidthSpec parse_fixed_width_spec(std::string_view inSpec, std::string_view inWhere);
/// The spec keys, for sources that mix them with their own URI options.
[[nodiscard]] bool is_fixed_width_key(std::string_view inKey) noexcept;

class FixedWidthParser {
 public:
  explicit FixedWidthParser(FixedWidthSpec inSpec);
  void feed(std::string_view inLine, ReadBatch& out);
  void finish(ReadBatch& out) { mTiming.flush(out.events); }
  void note_reconnect() noexcept { mTiming.note_discontinuity(); }
  [[nodiscard]] const std::vector<Channel>& channels() const noexcept { return mChannels; }
  [[nodiscard]] const FixedWidthSpec& spec() const noexcept { return mSpec; }
  [[nodiscard]] std::int64_t line_number() const noexcept { return mLineNumber; }

 private:
  [[nodiscard]] std::optional<std::string_view> extract(const FixedField& inField, std::string_view inLine,
                                                        const std::vector<std::string_view>& inFields) const;
  FixedWidthSpec mSpec;
  std::vector<Channel> mChannels;
  std::int64_t mLineNumber = 0;
  std::int64_t mMeasurement = 0;  // measurement lines seen (the time base without a counter)
  double mTicksPerSample;
  TimingMonitor mTiming;
  std::vector<std::string_view> mFields;
  std::vector<double> mRow;
};

}  // namespace rigtwin::daq
