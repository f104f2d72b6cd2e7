// `rigtwin daq record`: every sample of a source into the project's SQLite file (issue 4
// "Recording"). Batching, WAL and the status column are db::SensorRunWriter's; this loop adds the
// run's life cycle: stale runs marked aborted at start, the run created once the channels are
// known (after the header of a CSV stream), bad lines and events kept, a signal ending the run
// as aborted after the last batch is flushed.
#include "daq_record.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "db_cli.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

volatile std::sig_atomic_t gStopSignal = 0;

extern "C" void on_stop_signal(int sig) { gStopSignal = sig; }

/// SIGINT/SIGTERM set a flag the loop polls (at least every 100 ms); restored on scope exit.
class StopSignals {
 public:
  StopSignals() {
    gStopSignal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &mOldInt);
    sigaction(SIGTERM, &sa, &mOldTerm);
  }
  ~StopSignals() {
    sigaction(SIGINT, &mOldInt, nullptr);
    sigaction(SIGTERM, &mOldTerm, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction mOldInt {};
  struct sigaction mOldTerm {};
};

std::string metadata_json(const daq::LogMetadata& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : m.entries) j[k] = v;
  return j.dump();
}

}  // namespace

RecordResult record_run(const RecordOptions& opt) {
  using Clock = std::chrono::steady_clock;
  RecordResult result;
  auto source = daq::open_source(opt.source);  // a bad URI or replay header fails before the
  source->start();                             // file is touched
  std::optional<db::Connection> conn;
  with_db_errors([&] { conn.emplace(open_db_for_write(opt.db)); });
  result.stale_runs_aborted = db::mark_stale_runs_aborted(*conn);
  if (result.stale_runs_aborted > 0) {
    spdlog::warn("marked {} run(s) left 'running' by a killed recorder as aborted", result.stale_runs_aborted);
  }

  StopSignals signals;
  std::unique_ptr<db::SensorRunWriter> writer;
  std::ofstream log_file;
  std::unique_ptr<daq::LogWriter> log_writer;
  std::vector<daq::LineError> early_errors;  // before the run exists (a CSV stream's header)
  std::vector<daq::StreamEvent> early_events;
  std::optional<std::int64_t> first_tick;
  std::int64_t last_tick = 0;
  double resolution_s = source->tick_resolution_s();
  const auto wall_start = Clock::now();
  auto last_progress = wall_start;
  std::uint64_t progress_samples = 0;
  bool done = false;
  std::string status = "complete";

  auto create_run = [&](const std::vector<daq::Channel>& channels, double resolution) {
    db::SensorRunInfo info;
    info.source_uri = opt.source;
    info.experiment_id = opt.experiment_id;
    for (const auto& c : channels) info.channels.push_back(c.name());
    info.tick_resolution_s = resolution;
    info.metadata_json = metadata_json(source->metadata());
    with_db_errors([&] { writer = std::make_unique<db::SensorRunWriter>(*conn, info); });
    result.run_id = writer->run_id();
    spdlog::info("recording {} into {} as run {} ({} channels)", opt.source, opt.db, result.run_id, channels.size());
    if (!opt.log_out.empty()) {
      log_file.open(opt.log_out, std::ios::binary | std::ios::trunc);
      if (!log_file) throw InputError("--log-out", fmt::format("cannot write '{}'", opt.log_out));
      log_writer = std::make_unique<daq::LogWriter>(log_file, channels, resolution);
      log_writer->write_metadata(source->metadata());
      log_writer->write_header();
    }
    for (const auto& e : early_errors) writer->quarantine(e.line_number, e.raw, e.reason);
    for (const auto& e : early_events) writer->event(e.tick, daq::to_string(e.kind), e.detail);
    early_errors.clear();
    early_events.clear();
  };

  try {
    while (!done) {
      if (gStopSignal != 0) {
        status = "aborted";
        result.signal = gStopSignal;
        spdlog::warn("signal {}: stopping, run ends as aborted", static_cast<int>(gStopSignal));
        break;
      }
      daq::ReadBatch batch = source->read(std::chrono::milliseconds(100));
      if (!writer && batch.samples.rows() > 0) {
        resolution_s = batch.samples.tick_resolution_s;
        create_run(batch.samples.channels, resolution_s);
      }
      std::size_t rows = batch.samples.rows();
      if (rows > 0 && !first_tick) first_tick = batch.samples.ticks.front();
      if (opt.duration_s && first_tick && rows > 0) {  // keep only rows inside the duration
        const auto end_tick = *first_tick + static_cast<std::int64_t>(std::llround(*opt.duration_s / resolution_s));
        while (rows > 0 && batch.samples.ticks[rows - 1] >= end_tick) --rows;
        if (rows < batch.samples.rows()) done = true;
      }
      if (writer) {
        const std::size_t w = batch.samples.width();
        for (std::size_t r = 0; r < rows; ++r) {
          writer->append(batch.samples.ticks[r], std::span<const double>(batch.samples.values_m.data() + r * w, w));
          if (log_writer) log_writer->write_row(batch.samples.ticks[r], batch.samples.values_m.data() + r * w);
        }
        for (const auto& e : batch.errors) writer->quarantine(e.line_number, e.raw, e.reason);
        for (const auto& e : batch.events) writer->event(e.tick, daq::to_string(e.kind), e.detail);
        // The writer commits by age when rows arrive; a source gone quiet must not leave the
        // last rows uncommitted (kill -9 would lose them), so commit on an idle read too.
        if (rows == 0) writer->flush();
      } else {
        early_errors.insert(early_errors.end(), batch.errors.begin(), batch.errors.end());
        early_events.insert(early_events.end(), batch.events.begin(), batch.events.end());
      }
      if (rows > 0) last_tick = batch.samples.ticks[rows - 1];
      result.samples += rows;
      result.values += rows * batch.samples.width();
      result.bad_lines += batch.errors.size();
      result.events += batch.events.size();
      if (batch.finished) done = true;
      const auto now = Clock::now();
      if (opt.duration_s && std::chrono::duration<double>(now - wall_start).count() >= *opt.duration_s + 1.0) {
        done = true;  // a silent live source: stop on the wall clock, one second of grace
      }
      if (!opt.quiet && now - last_progress >= std::chrono::seconds(1)) {
        const double dt = std::chrono::duration<double>(now - last_progress).count();
        spdlog::info("{} samples ({:.0f}/s), {} bad lines, {} events", result.samples,
                     static_cast<double>(result.samples - progress_samples) / dt, result.bad_lines, result.events);
        last_progress = now;
        progress_samples = result.samples;
      }
    }
  } catch (...) {
    // A header that changes mid-stream, a full disk: keep what was recorded, mark it aborted.
    if (writer) writer->finish(db::RunStatus::aborted);
    source->stop();
    throw;
  }
  source->stop();
  if (!writer && !early_errors.empty() && !source->channels().empty()) create_run(source->channels(), resolution_s);
  if (writer) writer->finish(status == "complete" ? db::RunStatus::complete : db::RunStatus::aborted);
  if (log_file.is_open()) log_file.flush();
  result.status = writer ? status : "empty";
  result.stream_s = first_tick ? static_cast<double>(last_tick - *first_tick) * resolution_s : 0.0;
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace rigtwin::app
