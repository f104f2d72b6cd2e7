// `rigtwin daq record|runs|simulate` (and `daq analyze` and `daq export`, registered from their own files):
// displacement streams from serial, TCP, a replayed log or the virtual rig (daq/) into the
// project's SQLite file (db/). Sources are named by URI; see docs/daq-format.md.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "live_monitor.hpp"
#include "rigtwin/record/recorder.hpp"
#include "db_cli.hpp"
#include "rig_json.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

struct DaqArgs {
  std::string source = "virtual:";
  std::string db = cDefaultDbFile;
  std::string experiment, duration_s, log_out, out, start_time, queue_mb, lock_timeout_s, rig;
  bool quiet = false;
  bool json = false;
  ServeFlags serve;
};

/// The sensor records in force on rig `rig` (`rigtwin sensor add`), to apply while recording.
std::vector<record::ChannelCalibration> rig_calibrations(const std::string& file, const std::string& rig_name) {
  std::vector<record::ChannelCalibration> out;
  with_db_errors([&] {
    auto conn = open_db_for_read(file);
    const db::Rig rig = db::require_rig(conn, rig_name);
    for (const db::SensorRecord& s : db::current_sensor_records(conn, rig.id)) {
      nlohmann::ordered_json j = sensor_record_json(s);
      j.erase("current");  // stored with the run: what was applied, not whether it is still in force
      j.erase("note");
      out.push_back({s.channel, s.gain, s.offset_m, j.dump()});
    }
    if (out.empty()) {
      throw InputError("--rig", fmt::format("rig '{}' has no sensor records (add them with `rigtwin sensor add`, or "
                                            "record without --rig)", rig.name));
    }
  }, {{"rig", "--rig"}});
  return out;
}

void run_record(const DaqArgs& a) {
  record::RecordOptions o;
  o.source = a.source;
  o.db = a.db;
  o.log_out = a.log_out;
  o.quiet = a.quiet;
  if (!a.experiment.empty()) {
    const double id = parse_number(a.experiment, "--experiment");
    if (id < 1 || id != static_cast<double>(static_cast<std::int64_t>(id))) {
      throw InputError("--experiment", fmt::format("expected an experiment id (a positive integer), got '{}'", a.experiment));
    }
    o.experiment_id = static_cast<std::int64_t>(id);
  }
  if (!a.duration_s.empty()) o.duration_s = require_positive(parse_number(a.duration_s, "--duration-s"), "--duration-s");
  if (!a.queue_mb.empty()) {
    const double mb = require_positive(parse_number(a.queue_mb, "--queue-mb"), "--queue-mb");
    if (mb > 65536) throw InputError("--queue-mb", fmt::format("at most 65536 MiB, got {}", a.queue_mb));
    o.queue_bytes = static_cast<std::size_t>(mb * 1024 * 1024);
  }
  if (!a.lock_timeout_s.empty()) {
    const double s = require_non_negative(parse_number(a.lock_timeout_s, "--lock-timeout-s"), "--lock-timeout-s");
    if (s > 86400) throw InputError("--lock-timeout-s", fmt::format("at most 86400 s, got {}", a.lock_timeout_s));
    o.busy_timeout_ms = static_cast<int>(std::lround(s * 1000));
  }
  if (!a.rig.empty()) o.calibrations = rig_calibrations(a.db, a.rig);
  // The server first: a port in use or a missing --token fails before anything is recorded.
  std::unique_ptr<LiveMonitor> live;
  if (!a.serve.serve.empty()) {
    live = std::make_unique<LiveMonitor>(a.serve, a.source, [&](monitor::LiveStatus& status) {
      attach_live_twin(status, a.db, o.experiment_id);
    });
    o.observer = live.get();
  } else if ((a.serve.token_option && a.serve.token_option->count() > 0) || !a.serve.fit_window_s.empty()) {
    throw InputError("--serve", "--token and --fit-window-s are for the live monitor: give --serve [ADDR:]PORT too");
  }
  record::RecordResult r;
  with_db_errors([&] { r = record::record_run(o); },
                 {{o.db, "--db"}, {o.log_out, "--log-out"}, {"sensor_calibration", "--rig"}});
  if (a.json) {
    print_json({{"run_id", r.run_id}, {"status", r.status}, {"samples", r.samples}, {"values", r.values},
                {"bad_lines", r.bad_lines}, {"events", r.events}, {"gaps", r.gaps}, {"reconnects", r.reconnects},
                {"stream_duration_s", r.stream_s},
                {"wall_time_s", r.wall_s}, {"stale_runs_aborted", r.stale_runs_aborted}, {"db", a.db},
                {"backpressure_events", r.backpressure_events}, {"read_paused_s", r.read_paused_s},
                {"queue_high_water_bytes", r.queue_high_water_bytes}});
  } else if (r.run_id == 0) {
    std::cout << "nothing recorded: no samples arrived from " << a.source << '\n';
  } else {
    std::cout << fmt::format("run {}: {}, {} samples ({} values) over {:.3f} s, {} bad lines quarantined, {} events\n",
                             r.run_id, r.status, r.samples, r.values, r.stream_s, r.bad_lines, r.events);
  }
  if (r.signal != 0) {  // conventional 128 + signal, after everything is flushed and closed
    live.reset();  // std::exit does not unwind: stop the server's thread first
    std::cout.flush();
    std::exit(128 + r.signal);
  }
  if (r.run_id == 0) throw InputError("--source", "no samples arrived; nothing was recorded");
}

void run_list(const DaqArgs& a) {
  std::vector<db::SensorRunSummary> runs;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    runs = db::list_sensor_runs(conn);
  });
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : runs) {
      j.push_back({{"run_id", r.run_id}, {"status", std::string(db::to_string(r.status))}, {"source_uri", r.source_uri},
                   {"experiment_id", r.experiment_id ? nlohmann::json(*r.experiment_id) : nlohmann::json(nullptr)},
                   {"channels", r.channels}, {"tick_resolution_s", r.tick_resolution_s}, {"samples", r.tick_count},
                   {"bad_lines", r.quarantined}, {"events", r.events}, {"started_at", r.started_at},
                   {"ended_at", r.ended_at}});
    }
    print_json(j);
    return;
  }
  if (runs.empty()) {
    std::cout << "no sensor runs in " << a.db << '\n';
    return;
  }
  std::cout << fmt::format("{:>4}  {:<9} {:>9} {:>6} {:>6}  {:<24} {}\n", "id", "status", "samples", "bad", "events",
                           "started_at", "source");
  for (const auto& r : runs) {
    std::cout << fmt::format("{:>4}  {:<9} {:>9} {:>6} {:>6}  {:<24} {}\n", r.run_id, db::to_string(r.status),
                             r.tick_count, r.quarantined, r.events, r.started_at, r.source_uri);
  }
}

void run_simulate(const DaqArgs& a) {
  const auto uri = daq::parse_source_uri(a.source);
  if (uri.scheme != "virtual") throw InputError("--source", fmt::format("simulate needs a virtual: source, got '{}'", a.source));
  if (a.out.empty()) throw InputError("--out", "expected an output file name");
  daq::VirtualRig rig(daq::virtual_rig_config_from_uri(uri));
  daq::LogMetadata meta = rig.metadata();
  meta.set("start_time", a.start_time.empty() ? db::utc_now_iso8601() : a.start_time);
  meta.set("source", a.source);
  // Written to a temporary beside the target and renamed: never a half-written log.
  const std::filesystem::path out(a.out);
  const std::filesystem::path tmp = out.string() + ".part";
  std::int64_t rows = 0;
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("--out", fmt::format("cannot write '{}'", a.out));
    daq::LogWriter w(f, rig.config().channels, rig.config().tick_resolution_s);
    w.write_metadata(meta);
    w.write_header();
    daq::ReadBatch batch;
    bool more = true;
    while (more) {
      batch.samples.clear_rows();
      batch.events.clear();
      more = rig.generate(8192, batch);
      w.write_block(batch.samples);
    }
    rows = w.rows_written();
    f.flush();
    if (!f) {
      std::filesystem::remove(tmp);
      throw InputError("--out", fmt::format("writing '{}' failed", a.out));
    }
  }
  std::filesystem::rename(tmp, out);
  if (a.json) {
    print_json({{"out", a.out}, {"samples", rows}, {"channels", rig.config().channels.size()},
                {"sample_rate_hz", rig.config().sample_rate_hz}});
  } else {
    std::cout << fmt::format("wrote {} samples x {} channels to {}\n", rows, rig.config().channels.size(), a.out);
  }
}

}  // namespace

void add_daq_command(CLI::App& root) {
  auto* daq = root.add_subcommand("daq", "displacement sensors: record, list, simulate and analyze streams");
  daq->require_subcommand(1);
  auto args = std::make_shared<DaqArgs>();

  auto* rec = daq->add_subcommand("record", "record a source (serial:, tcp:, replay:, virtual:) into the SQLite file");
  rec->add_option("--source", args->source, "source URI, e.g. serial:/dev/ttyUSB0?baud=115200, tcp:HOST:PORT, "
                                            "replay:FILE?speed=max, virtual:?fx=30 (docs/daq-format.md)")
      ->required();
  add_db_option(rec, args->db, "project SQLite file (created if missing)");
  rec->add_option("--experiment", args->experiment, "experiment id this run belongs to");
  rec->add_option("--rig", args->rig, "apply this rig's sensor records (gain, offset; `rigtwin sensor add`) and store "
                                      "them with the run");
  rec->add_option("--duration-s", args->duration_s, "stop after this much stream time (s)");
  rec->add_option("--log-out", args->log_out, "also write the samples to this CSV log");
  rec->add_option("--queue-mb", args->queue_mb, "memory between reading and writing (MiB, default 64); when full, "
                                              "reading pauses and a backpressure event is recorded");
  rec->add_option("--lock-timeout-s", args->lock_timeout_s, "wait this long for another process's write lock at "
                                                          "start (s, default 5)");
  rec->add_flag("--quiet", args->quiet, "no progress lines on stderr");
  add_serve_options(rec, args->serve);
  rec->add_flag("--json", args->json, "print the summary as JSON");
  rec->callback([args] { run_record(*args); });

  auto* runs = daq->add_subcommand("runs", "list the sensor runs in the SQLite file");
  add_db_option(runs, args->db, "project SQLite file");
  runs->add_flag("--json", args->json, "print JSON");
  runs->callback([args] { run_list(*args); });

  auto* sim = daq->add_subcommand("simulate", "write the virtual rig's output as a CSV log");
  sim->add_option("--source", args->source, "virtual:?... URI (docs/daq-format.md)")->capture_default_str();
  sim->add_option("--out", args->out, "output CSV file")->required();
  sim->add_option("--start-time", args->start_time, "start_time metadata (default: now, UTC)");
  sim->add_flag("--json", args->json, "print the summary as JSON");
  sim->callback([args] { run_simulate(*args); });

  add_daq_analyze_subcommand(*daq);
  add_daq_export_subcommand(*daq);
}

}  // namespace rigtwin::app
