// Fixed-width / field-indexed ASCII sensor lines (Keyence LK-G, Micro-Epsilon optoNCDT style).
#include <charconv>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "rigtwin/daq/fixed_width.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/uri.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

std::size_t parse_index(std::string_view text, std::string_view where, std::string_view what) {
  std::size_t v = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc{} || ptr != end) {
    throw InputError(std::string(where), fmt::format("{}: expected a non-negative integer, got '{}'", what, text));
  }
  return v;
}

/// "top.z:1,middle.z:2" or, with ranges, "top.z:3-11".
std::vector<FixedField> parse_field_list(std::string_view text, bool ranges, std::string_view where) {
  std::vector<FixedField> out;
  std::vector<std::string_view> items;
  split_fields(text, ',', items);
  for (auto item : items) {
    item = trim(item);
    const auto colon = item.find(':');
    if (colon == std::string_view::npos) {
      throw InputError(std::string(where), fmt::format("expected channel:{} (e.g. top.z:{}), got '{}'",
                                                       ranges ? "begin-end" : "index", ranges ? "0-9" : "1", item));
    }
    const auto channel = parse_channel(item.substr(0, colon));
    if (!channel) {
      throw InputError(std::string(where), fmt::format("unknown channel '{}' (expected e.g. top.z)", item.substr(0, colon)));
    }
    FixedField f{*channel, std::nullopt, 0, 0};
    const std::string_view ref = item.substr(colon + 1);
    if (ranges) {
      const auto dash = ref.find('-');
      if (dash == std::string_view::npos) {
        throw InputError(std::string(where), fmt::format("expected a column range begin-end, got '{}'", ref));
      }
      f.column_begin = parse_index(ref.substr(0, dash), where, "column");
      f.column_end = parse_index(ref.substr(dash + 1), where, "column");
      if (f.column_end <= f.column_begin) {
        throw InputError(std::string(where), fmt::format("empty column range '{}'", ref));
      }
    } else {
      f.field_index = parse_index(ref, where, "field");
    }
    for (const auto& g : out) {
      if (g.channel == f.channel) throw InputError(std::string(where), fmt::format("channel {} given twice", f.channel.name()));
    }
    out.push_back(f);
  }
  return out;
}

/// A sensor's error reading: a sign and then only F, X or '-' (out of range, no target, alarm).
bool is_error_reading(std::string_view text) {
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) text.remove_prefix(1);
  if (text.empty()) return false;
  for (char c : text) {
    if (c != 'F' && c != 'X' && c != '-' && c != 'f' && c != 'x') return false;
  }
  return true;
}

}  // namespace

bool is_fixed_width_key(std::string_view inKey) noexcept {
  return inKey == "fields" || inKey == "columns" || inKey == "sep" || inKey == "unit" || inKey == "scale" ||
         inKey == "rate_hz" || inKey == "counter";
}

FixedWidthSpec parse_fixed_width_spec(const std::vector<std::pair<std::string, std::string>>& inItems,
                                      std::string_view inWhere) {
  FixedWidthSpec spec;
  const std::string where(inWhere);
  for (const auto& [key, value] : inItems) {
    const std::string item_where = where + " " + key;
    if (key == "fields") {
      auto f = parse_field_list(value, false, item_where);
      spec.fields.insert(spec.fields.end(), f.begin(), f.end());
    } else if (key == "columns") {
      auto f = parse_field_list(value, true, item_where);
      spec.fields.insert(spec.fields.end(), f.begin(), f.end());
    } else if (key == "sep") {
      if (value == "comma" || value == ",") spec.separator = ',';
      else if (value == "semicolon" || value == ";") spec.separator = ';';
      else if (value == "space" || value == " ") spec.separator = ' ';
      else if (value == "tab") spec.separator = '\t';
      else throw InputError(item_where, fmt::format("expected comma|semicolon|space|tab, got '{}'", value));
    } else if (key == "unit") {
      if (value == "mm") spec.unit_m = 1e-3;
      else if (value == "um" || value == "µm") spec.unit_m = 1e-6;
      else if (value == "m") spec.unit_m = 1.0;
      else throw InputError(item_where, fmt::format("expected mm|um|m, got '{}'", value));
    } else if (key == "scale") {
      const auto s = parse_double(trim(value));
      if (!s || !std::isfinite(*s) || *s == 0.0) throw InputError(item_where, fmt::format("expected a non-zero number, got '{}'", value));
      spec.scale = *s;
    } else if (key == "rate_hz") {
      const auto r = parse_double(trim(value));
      if (!r || !std::isfinite(*r) || *r <= 0.0) throw InputError(item_where, fmt::format("expected a rate > 0 Hz, got '{}'", value));
      // One sample per tick at most, one per kMaxAbsTick ticks at least (fuzz finding: a rate
      // of 1e-300 Hz made every tick overflow).
      if (*r > 1.0 / spec.tick_resolution_s || *r < 1.0 / (static_cast<double>(kMaxAbsTick) * spec.tick_resolution_s))
        throw InputError(item_where, fmt::format("expected a rate between {:.3g} Hz and {:.3g} Hz, got '{}'",
                                                 1.0 / (static_cast<double>(kMaxAbsTick) * spec.tick_resolution_s),
                                                 1.0 / spec.tick_resolution_s, value));
      spec.sample_rate_hz = *r;
    } else if (key == "counter") {
      spec.counter_field = parse_index(trim(value), item_where, "counter field");
    } else {
      throw InputError(item_where, fmt::format("unknown sensor-format key '{}' (fields, columns, sep, unit, scale, "
                                               "rate_hz, counter)", key));
    }
  }
  // Mixing field indices and column ranges is allowed only if all are one kind: a line is
  // either delimited or fixed-width.
  bool any_index = false, any_range = false;
  for (const auto& f : spec.fields) (f.field_index ? any_index : any_range) = true;
  if (spec.fields.empty()) throw InputError(where, "sensor format needs fields=channel:index,... or columns=channel:b-e,...");
  if (any_index && any_range) throw InputError(where, "use either fields= or columns=, not both");
  if (spec.sample_rate_hz <= 0.0) throw InputError(where + " rate_hz", "sensor format needs rate_hz (the sensor's sampling rate)");
  if (spec.counter_field && any_range) throw InputError(where + " counter", "counter needs fields=, not columns=");
  return spec;
}

FixedWidthSpec parse_fixed_width_spec(std::string_view inSpec, std::string_view inWhere) {
  return parse_fixed_width_spec(parse_query(inSpec, inWhere), inWhere);
}

FixedWidthParser::FixedWidthParser(FixedWidthSpec inSpec)
    : mSpec(std::move(inSpec)),
      mTicksPerSample(1.0 / (mSpec.sample_rate_hz * mSpec.tick_resolution_s)),
      mTiming(mSpec.tick_resolution_s, std::llround(mTicksPerSample)) {
  for (const auto& f : mSpec.fields) mChannels.push_back(f.channel);
  mRow.resize(mChannels.size());
}

std::optional<std::string_view> FixedWidthParser::extract(const FixedField& inField, std::string_view inLine,
                                                          const std::vector<std::string_view>& inFields) const {
  if (inField.field_index) {
    if (*inField.field_index >= inFields.size()) return std::nullopt;
    return trim(inFields[*inField.field_index]);
  }
  if (inField.column_end > inLine.size()) return std::nullopt;
  return trim(inLine.substr(inField.column_begin, inField.column_end - inField.column_begin));
}

void FixedWidthParser::feed(std::string_view inLine, ReadBatch& out) {
  ++mLineNumber;
  if (!inLine.empty() && inLine.back() == '\r') inLine.remove_suffix(1);
  if (trim(inLine).empty()) return;
  auto reject = [&](std::string reason) {
    out.errors.push_back({mLineNumber, std::string(inLine.substr(0, kMaxLineLength)), std::move(reason)});
  };
  const std::int64_t measurement = mMeasurement++;  // a bad line still took one sample period
  if (inLine.size() > kMaxLineLength) {
    reject(fmt::format("line longer than {} bytes", kMaxLineLength));
    return;
  }
  mFields.clear();
  if (mSpec.separator == ' ') {
    std::size_t i = 0;
    while (i < inLine.size()) {
      i = inLine.find_first_not_of(" \t", i);
      if (i == std::string_view::npos) break;
      const auto end = std::min(inLine.find_first_of(" \t", i), inLine.size());
      mFields.push_back(inLine.substr(i, end - i));
      i = end;
    }
  } else {
    split_fields(inLine, mSpec.separator, mFields);
  }
  for (std::size_t c = 0; c < mSpec.fields.size(); ++c) {
    const auto& f = mSpec.fields[c];
    const auto text = extract(f, inLine, mFields);
    if (!text) {
      reject(f.field_index ? fmt::format("truncated line: no field {} for {}", *f.field_index, f.channel.name())
                           : fmt::format("truncated line: {} chars, {} needs columns {}-{}", inLine.size(),
                                         f.channel.name(), f.column_begin, f.column_end));
      return;
    }
    if (is_error_reading(*text)) {
      mRow[c] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const auto v = parse_double(*text);
    if (!v) {
      reject(fmt::format("{}: not a number: '{}'", f.channel.name(), *text));
      return;
    }
    if (!std::isfinite(*v)) {
      reject(fmt::format("{}: non-finite reading '{}'", f.channel.name(), *text));
      return;
    }
    mRow[c] = *v * mSpec.scale * mSpec.unit_m;
  }
  double sample_number = static_cast<double>(measurement);
  if (mSpec.counter_field) {
    const auto text = *mSpec.counter_field < mFields.size() ? trim(mFields[*mSpec.counter_field]) : std::string_view{};
    const auto n = parse_double(text);
    if (!n || !std::isfinite(*n)) {
      reject(fmt::format("sample counter: not a number: '{}'", text));
      return;
    }
    // Fuzz finding: a counter of 1e300 made llround overflow and the tick arithmetic with it.
    if (std::abs(*n * mTicksPerSample) > static_cast<double>(kMaxAbsTick)) {
      reject(fmt::format("sample counter out of range: '{}'", text));
      return;
    }
    sample_number = *n;
  }
  const std::int64_t tick = std::llround(sample_number * mTicksPerSample);
  if (!mTiming.observe(tick, out.events)) {
    reject(out.events.back().detail);
    return;
  }
  if (out.samples.channels.empty()) {
    out.samples.channels = mChannels;
    out.samples.tick_resolution_s = mSpec.tick_resolution_s;
  }
  out.samples.ticks.push_back(tick);
  out.samples.values_m.insert(out.samples.values_m.end(), mRow.begin(), mRow.end());
}

}  // namespace rigtwin::daq
