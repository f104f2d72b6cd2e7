// Streaming parser for the CSV displacement format (docs/daq-format.md).
#include <charconv>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "rigtwin/daq/decimal_unit.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::daq {

std::string_view trim(std::string_view inText) noexcept {
  const auto first = inText.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = inText.find_last_not_of(" \t\r");
  return inText.substr(first, last - first + 1);
}

void split_fields(std::string_view inLine, char inSeparator, std::vector<std::string_view>& outFields) {
  outFields.clear();
  std::size_t start = 0;
  for (;;) {
    const auto pos = inLine.find(inSeparator, start);
    if (pos == std::string_view::npos) {
      outFields.push_back(inLine.substr(start));
      return;
    }
    outFields.push_back(inLine.substr(start, pos - start));
    start = pos + 1;
  }
}

std::optional<double> parse_double(std::string_view inText) noexcept { return model::parse_number(inText); }

std::optional<std::string> LogMetadata::get(std::string_view key) const {
  for (const auto& [k, v] : entries) {
    if (k == key) return v;
  }
  return std::nullopt;
}

void LogMetadata::set(std::string key, std::string value) {
  for (auto& [k, v] : entries) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  entries.emplace_back(std::move(key), std::move(value));
}

LogLineParser::LogLineParser(std::string inSourceName, double inTickResolution_s)
    : mSource(std::move(inSourceName)), mResolution_s(inTickResolution_s), mTiming(inTickResolution_s) {}

std::int64_t LogLineParser::to_ticks(double inTime_s, double inResolution_s) noexcept {
  return std::llround(inTime_s / inResolution_s);
}

std::string LogLineParser::where() const { return fmt::format("{}:{}", mSource, mLineNumber); }

void LogLineParser::feed(std::string_view inLine, ReadBatch& out) {
  ++mLineNumber;
  if (!inLine.empty() && inLine.back() == '\r') inLine.remove_suffix(1);
  if (inLine.size() > kMaxLineLength) {
    out.errors.push_back({mLineNumber, std::string(inLine.substr(0, kMaxLineLength)),
                          fmt::format("line longer than {} bytes", kMaxLineLength)});
    return;
  }
  const std::string_view text = trim(inLine);
  if (text.empty()) return;
  if (text.front() == '#') {
    if (!has_header()) parse_metadata(text.substr(1));
    return;  // after the header a '#' line is a comment
  }
  const std::string_view first = trim(text.substr(0, text.find(',')));
  if (!has_header()) {
    if (parse_double(first)) {  // a row before any header: a stream joined mid-way
      out.errors.push_back({mLineNumber, std::string(inLine), "data row before the header line"});
      return;
    }
    parse_header(text);
    return;
  }
  if (first == "time_s") {
    if (text == mHeaderLine) return;  // the header again, e.g. after a reconnect
    throw InputError(where(), fmt::format("header changed mid-stream: '{}' after '{}'", text, mHeaderLine));
  }
  parse_row(inLine, out);
}

void LogLineParser::finish(ReadBatch& out) { mTiming.flush(out.events); }

void LogLineParser::parse_metadata(std::string_view inLine) {
  const std::string_view text = trim(inLine);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) return;  // a plain comment
  std::string key{trim(text.substr(0, colon))};
  std::string value{trim(text.substr(colon + 1))};
  if (key.empty()) return;
  if (key == "tick_resolution_s") {
    const auto r = parse_double(value);
    if (!r || !std::isfinite(*r) || *r <= 0.0 || *r > 1.0) {
      throw InputError(where(), fmt::format("tick_resolution_s must be in (0, 1] s, got '{}'", value));
    }
    mResolution_s = *r;
    mTiming = TimingMonitor(mResolution_s);
  } else if (key == "sample_rate_hz") {
    const auto f = parse_double(value);
    if (!f || !std::isfinite(*f) || *f <= 0.0) {
      throw InputError(where(), fmt::format("sample_rate_hz must be a number > 0, got '{}'", value));
    }
    // An interval of 1 ... kMaxAbsTick ticks; the ratio is checked before llround (fuzz finding:
    // 2e-13 Hz gave an interval whose multiples overflowed).
    const double interval_ticks = 1.0 / (*f * mResolution_s);
    if (!(interval_ticks >= 0.5) || interval_ticks > static_cast<double>(kMaxAbsTick)) {
      throw InputError(where(), fmt::format("sample_rate_hz must lie between {:.3g} Hz and {:.3g} Hz (one sample per "
                                            "tick of {} s), got '{}'",
                                            1.0 / (static_cast<double>(kMaxAbsTick) * mResolution_s),
                                            1.0 / mResolution_s, mResolution_s, value));
    }
    mTiming = TimingMonitor(mResolution_s, std::llround(interval_ticks));
  }
  mMetadata.set(std::move(key), std::move(value));
}

void LogLineParser::parse_header(std::string_view inLine) {
  std::vector<std::string_view> fields;
  split_fields(inLine, ',', fields);
  const std::string_view first = trim(fields.front());
  if (first != "time_s") {
    for (std::size_t i = 1; i < fields.size(); ++i) {
      if (trim(fields[i]) == "time_s") {
        throw InputError(where(), fmt::format("column 1: time_s must be the first column, found it in column {}",
                                              i + 1));
      }
    }
    throw InputError(where(), fmt::format("column 1: expected the header to start with time_s, got '{}' "
                                          "(header: time_s,<table>.<axis>_mm,...)",
                                          first));
  }
  std::vector<Channel> channels;
  for (std::size_t i = 1; i < fields.size(); ++i) {
    const std::string_view name = trim(fields[i]);
    const auto channel = parse_csv_column(name);
    if (!channel) {
      throw InputError(where(), fmt::format("column {}: unknown column '{}' (expected <table>.<axis>_mm, "
                                            "<table>.<axis>.accel_m_s2, <table>.temperature_c or "
                                            "<table>.humidity_percent with table top|middle|bottom and axis "
                                            "x|y|z, e.g. top.x_mm)",
                                            i + 1, name));
    }
    for (const auto& c : channels) {
      if (c == *channel) throw InputError(where(), fmt::format("column {}: duplicate column '{}'", i + 1, name));
    }
    channels.push_back(*channel);
  }
  if (channels.empty()) {
    throw InputError(where(), "header has time_s but no channel columns (e.g. time_s,top.x_mm)");
  }
  mChannels = std::move(channels);
  mHeaderLine = std::string(trim(inLine));
  mRow.resize(mChannels.size());
}

void LogLineParser::ensure_block(ReadBatch& out) const {
  if (out.samples.channels.empty()) {
    out.samples.channels = mChannels;
    out.samples.tick_resolution_s = mResolution_s;
  }
}

void LogLineParser::parse_row(std::string_view inLine, ReadBatch& out) {
  thread_local std::vector<std::string_view> fields;
  split_fields(inLine, ',', fields);
  const std::size_t expected = mChannels.size() + 1;
  auto reject = [&](std::string reason) { out.errors.push_back({mLineNumber, std::string(inLine), std::move(reason)}); };
  if (fields.size() != expected) {
    reject(fields.size() < expected
               ? fmt::format("truncated line: expected {} fields, got {}", expected, fields.size())
               : fmt::format("expected {} fields, got {}", expected, fields.size()));
    return;
  }
  const std::string_view time_text = trim(fields[0]);
  const auto t = parse_double(time_text);
  if (!t) {
    reject(fmt::format("time_s: not a number: '{}'", time_text));
    return;
  }
  if (!std::isfinite(*t)) {
    reject(fmt::format("time_s: not a finite time: '{}'", time_text));
    return;
  }
  // Keeps llround and the timing monitor's tick arithmetic in range (fuzz finding, kMaxAbsTick).
  if (std::abs(*t / mResolution_s) > static_cast<double>(kMaxAbsTick)) {
    reject(fmt::format("time_s: out of range: '{}' (at most {:.4g} s)", time_text,
                       static_cast<double>(kMaxAbsTick) * mResolution_s));
    return;
  }
  for (std::size_t c = 0; c < mChannels.size(); ++c) {
    const std::string_view text = trim(fields[c + 1]);
    if (text.empty()) {
      mRow[c] = std::numeric_limits<double>::quiet_NaN();  // a missing reading
      continue;
    }
    // The column's unit -> SI (mm -> m, percent -> fraction), exactly (decimal_unit.hpp)
    const auto v = parse_decimal_in_unit(text, mChannels[c].log_unit_exponent());
    if (!v) {
      reject(fmt::format("{}: not a number: '{}'", mChannels[c].csv_column(), text));
      return;
    }
    if (!std::isfinite(*v)) {
      reject(fmt::format("{}: non-finite value '{}' (leave the field empty for a missing reading)",
                         mChannels[c].csv_column(), text));
      return;
    }
    mRow[c] = *v;
  }
  const std::int64_t tick = to_ticks(*t, mResolution_s);
  if (!mTiming.observe(tick, out.events)) {
    reject(out.events.back().detail);
    return;
  }
  ensure_block(out);
  out.samples.ticks.push_back(tick);
  out.samples.values_m.insert(out.samples.values_m.end(), mRow.begin(), mRow.end());
  ++mSamples;
}

}  // namespace rigtwin::daq
