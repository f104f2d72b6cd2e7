#include "daq_analyze_input.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>

#include "db_cli.hpp"
#include "rigtwin/daq/channel.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

/// Moves a batch's row-major samples into the per-channel columns.
void append_columns(daq::SampleBlock& block, AnalysisInput& in) {
  const std::size_t w = block.width();
  for (std::size_t r = 0; r < block.rows(); ++r) {
    in.t_s.push_back(block.time_s(r));
    for (std::size_t c = 0; c < w; ++c) in.values_m[c].push_back(block.values_m[r * w + c]);
  }
  block.clear_rows();
}

}  // namespace

AnalysisInput load_analysis_log(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError("--log", fmt::format("cannot open '{}'", file));
  AnalysisInput in;
  in.source = "log " + file;
  daq::LogLineParser parser(file);
  daq::ReadBatch batch;
  std::string line;
  while (std::getline(f, line)) {
    parser.feed(line, batch);
    if (parser.has_header() && in.channels.empty()) {
      for (const auto& c : parser.channels()) in.channels.push_back(c.name());
      in.values_m.resize(in.channels.size());
    }
    if (batch.samples.rows() >= 65536) append_columns(batch.samples, in);
    in.bad_lines += batch.errors.size();
    batch.errors.clear();
    batch.events.clear();
  }
  if (f.bad()) throw InputError("--log", fmt::format("reading '{}' failed", file));
  parser.finish(batch);
  append_columns(batch.samples, in);
  in.bad_lines += batch.errors.size();
  if (!parser.has_header()) {
    throw InputError("--log", fmt::format("'{}' has no header line (expected time_s,<table>.<axis>_mm,...)", file));
  }
  if (in.t_s.empty()) throw InputError("--log", fmt::format("'{}' holds no samples", file));
  if (in.bad_lines > 0) spdlog::warn("{}: {} malformed lines skipped", file, in.bad_lines);
  return in;
}

AnalysisInput load_analysis_run(const std::string& db_file, std::int64_t run_id) {
  db::SensorRunData run;
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file);
    run = db::load_sensor_run(conn, run_id);
  });
  AnalysisInput in;
  in.source = fmt::format("run {} in {}", run_id, db_file);
  in.channels = run.info.channels;
  in.experiment_id = run.info.experiment_id;
  in.bad_lines = run.quarantined;
  in.t_s = run.times_s();
  for (std::size_t c = 0; c < in.channels.size(); ++c) in.values_m.push_back(run.channel_values_m(c));
  if (in.t_s.empty()) throw InputError("--run", fmt::format("sensor run {} holds no samples", run_id));
  if (run.status != db::RunStatus::complete) {
    spdlog::warn("sensor run {} is {}; analysing the samples it holds", run_id, db::to_string(run.status));
  }
  return in;
}

std::vector<std::size_t> select_channels(const AnalysisInput& input,
                                         const std::vector<std::string>& requested) {
  std::vector<std::size_t> out;
  if (requested.empty()) {
    for (std::size_t i = 0; i < input.channels.size(); ++i) out.push_back(i);
    return out;
  }
  for (const std::string& name : requested) {
    if (!daq::parse_channel(name)) {
      throw InputError("--channels", fmt::format("unknown channel '{}' (expected <table>.<axis>, table top|middle|"
                                                 "bottom, axis x|y|z; {} has {})",
                                                 name, input.source, fmt::join(input.channels, ", ")));
    }
    const auto it = std::find(input.channels.begin(), input.channels.end(), name);
    if (it == input.channels.end()) {
      throw InputError("--channels", fmt::format("channel '{}' is not in {}; it has {}", name, input.source,
                                                 fmt::join(input.channels, ", ")));
    }
    const auto idx = static_cast<std::size_t>(it - input.channels.begin());
    if (std::find(out.begin(), out.end(), idx) == out.end()) out.push_back(idx);
  }
  return out;
}

}  // namespace rigtwin::app
