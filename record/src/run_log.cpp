// See run_log.hpp.
#include "rigtwin/record/run_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "rigtwin/model/error.hpp"

namespace rigtwin::record {
namespace {

bool has_line_break(std::string_view s) { return s.find_first_of("\r\n") != std::string_view::npos; }

std::vector<daq::Channel> log_channels(const db::SensorRunData& run) {
  std::vector<daq::Channel> channels;
  for (const auto& name : run.info.channels) {
    const auto c = daq::parse_channel(name);
    if (!c) throw InputError("--run", fmt::format("sensor run {}: channel '{}' has no column in the log format", run.run_id, name));
    channels.push_back(*c);
  }
  return channels;
}

std::string header_line(const std::vector<daq::Channel>& channels) {
  std::string h = "time_s";
  for (const auto& c : channels) h += ',' + c.csv_column();
  return h;
}

/// Whether a parser rejects `raw` right after the header, with no row before it: then the line
/// is quarantined again wherever it stands and never becomes a sample.
bool rejected_on_its_own(const std::string& header, double resolution_s, const std::string& raw) {
  try {
    daq::LogLineParser p("export", resolution_s);
    daq::ReadBatch b;
    p.feed(header, b);
    p.feed(raw, b);
    return !b.errors.empty() && b.samples.rows() == 0;
  } catch (const InputError&) {  // e.g. a different header: never write it back raw
    return false;
  }
}

}  // namespace

daq::LogMetadata run_log_metadata(const db::SensorRunData& run, std::vector<std::string>& warnings) {
  daq::LogMetadata m;
  m.set("tick_resolution_s", fmt::format("{}", run.info.tick_resolution_s));
  const auto j = nlohmann::json::parse(run.info.metadata_json, nullptr, false);
  if (!j.is_object()) {
    if (!j.is_discarded() && !j.empty()) warnings.push_back("metadata_json is not a JSON object; left out");
    return m;
  }
  const auto text_of = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
  if (const auto it = j.find("sample_rate_hz"); it != j.end()) {
    // Only a rate the parser accepts at this resolution: a bad one would make the whole log unreadable.
    const std::string rate = text_of(*it);
    try {
      daq::LogLineParser p("export", run.info.tick_resolution_s);
      daq::ReadBatch b;
      p.feed("# tick_resolution_s: " + m.get("tick_resolution_s").value(), b);
      p.feed("# sample_rate_hz: " + rate, b);
      m.set("sample_rate_hz", rate);
    } catch (const InputError&) {
      warnings.push_back(fmt::format("sample_rate_hz '{}' is not valid at a tick of {} s; left out", rate,
                                     run.info.tick_resolution_s));
    }
  }
  for (const auto& [key, value] : j.items()) {
    if (key == "tick_resolution_s" || key == "sample_rate_hz") continue;
    if (key.empty() || key.find(':') != std::string::npos || has_line_break(key) || key.front() == ' ' ||
        key.back() == ' ') {
      warnings.push_back(fmt::format("metadata key {} cannot be a '# key: value' line; left out", nlohmann::json(key).dump()));
      continue;
    }
    std::string text = text_of(value);
    if (has_line_break(text)) {
      warnings.push_back(fmt::format("metadata {}: value has a line break; written as a JSON string", key));
      text = nlohmann::json(text).dump();
    }
    m.set(key, std::move(text));
  }
  return m;
}

RunLogResult write_run_log(std::ostream& out, const db::SensorRunData& run,
                           const std::vector<db::QuarantinedLine>& quarantined) {
  RunLogResult result;
  const auto channels = log_channels(run);
  const double resolution_s = run.info.tick_resolution_s;
  const std::string header = header_line(channels);

  // Each bad line, in arrival order, placed before the first sample after its own time.
  struct Placed {
    std::int64_t after_tick;
    std::string text;
  };
  std::vector<db::QuarantinedLine> lines = quarantined;
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.line_number < b.line_number; });
  std::vector<Placed> placed;
  std::int64_t key = std::numeric_limits<std::int64_t>::min();
  for (const auto& q : lines) {
    const std::string_view first = daq::trim(std::string_view(q.raw).substr(0, q.raw.find(',')));
    if (const auto t = daq::parse_double(first); t && std::isfinite(*t) &&
                                                 std::abs(*t / resolution_s) < static_cast<double>(daq::kMaxAbsTick)) {
      key = std::max(key, daq::LogLineParser::to_ticks(*t, resolution_s));
    }
    if (rejected_on_its_own(header, resolution_s, q.raw)) {
      placed.push_back({key, q.raw});
      ++result.quarantined_raw;
    } else {
      placed.push_back({key, fmt::format("# quarantined line {} ({}): {}", q.line_number, q.reason, q.raw)});
      ++result.quarantined_comments;
    }
  }

  daq::LogWriter w(out, channels, resolution_s);
  w.write_metadata(run_log_metadata(run, result.warnings));
  w.write_header();
  std::size_t next = 0;
  const std::size_t width = channels.size();
  for (std::size_t r = 0; r < run.ticks.size(); ++r) {
    for (; next < placed.size() && placed[next].after_tick < run.ticks[r]; ++next) out << placed[next].text << '\n';
    w.write_row(run.ticks[r], run.values_m.data() + r * width);
  }
  for (; next < placed.size(); ++next) out << placed[next].text << '\n';
  result.rows = w.rows_written();
  return result;
}

}  // namespace rigtwin::record
