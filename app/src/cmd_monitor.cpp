// `rigtwin monitor --db F [--run N] --serve [ADDR:]PORT`: the live page (issue 17) for a run that
// another process records into the same file, or the last one. SQLite's WAL lets this reader see
// each batch the recorder commits (every <= 0.25 s) without ever blocking it; the follower reads
// only what is new (the primary key (run_id, seq) makes that a range scan) and only the run's
// counters otherwise, so a long run costs no more to watch than a short one.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "live_monitor.hpp"
#include "rigtwin/daq/channel.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

std::atomic<int> gMonitorStop{0};
extern "C" void on_monitor_signal(int sig) { gMonitorStop.store(sig); }

struct MonitorArgs {
  std::string db = cDefaultDbFile;
  std::string run, duration_s;
  ServeFlags serve;
};

/// Rows to read back when starting on a run: enough for every window the page shows at any
/// sensor rate up to 40 kHz (2.5 s x 40 000), far less than a whole long run.
constexpr std::int64_t kStartRows = 100000;
constexpr std::size_t kMaxRowsPerRead = 50000;

std::vector<daq::Channel> channels_of(const db::SensorRunInfo& info, std::int64_t run_id) {
  std::vector<daq::Channel> out;
  for (const auto& name : info.channels) {
    const auto c = daq::parse_channel(name);
    if (!c) throw InputError("--run", fmt::format("sensor run {} has a channel '{}' rigtwin does not know", run_id, name));
    out.push_back(*c);
  }
  return out;
}

void run_monitor(const MonitorArgs& a) {
  if (a.serve.serve.empty()) throw InputError("--serve", "expected [ADDR:]PORT: the monitor serves its page there");
  if (!std::filesystem::exists(a.db)) throw InputError("--db", fmt::format("{} does not exist", a.db));
  std::optional<std::int64_t> fixed_run;
  if (!a.run.empty()) {
    const double id = parse_number(a.run, "--run");
    if (id < 1 || id != static_cast<double>(static_cast<std::int64_t>(id))) {
      throw InputError("--run", fmt::format("expected a sensor run id (a positive integer), got '{}'", a.run));
    }
    fixed_run = static_cast<std::int64_t>(id);
  }
  std::optional<double> duration_s;
  if (!a.duration_s.empty()) duration_s = require_positive(parse_number(a.duration_s, "--duration-s"), "--duration-s");

  std::optional<db::Connection> conn;
  with_db_errors([&] {
    conn.emplace(open_db_for_read(a.db));
    if (!db::newest_sensor_run(*conn)) {
      throw InputError("--db", fmt::format("{} holds no sensor runs to watch (record one with `rigtwin daq record`)", a.db));
    }
    if (fixed_run) (void)db::sensor_run_progress(*conn, *fixed_run);  // "--run: sensor run 42 not found"
  });

  LiveMonitor live(a.serve, a.db);  // after the checks: a bad file never opens a port
  struct sigaction sa {};
  sa.sa_handler = on_monitor_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  const auto start = std::chrono::steady_clock::now();
  std::int64_t run_id = 0;
  std::int64_t last_seq = -1;
  daq::SampleBlock block;
  std::string followed_state;
  with_db_errors([&] {
    while (gMonitorStop.load() == 0) {
      if (duration_s && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= *duration_s) break;
      // Without --run: the newest run, and the next one as soon as it starts.
      const std::int64_t want = fixed_run ? *fixed_run : db::newest_sensor_run(*conn).value_or(run_id);
      db::SensorRunProgress p = db::sensor_run_progress(*conn, want);
      if (want != run_id) {
        run_id = want;
        block.channels = channels_of(p.info, run_id);
        block.tick_resolution_s = p.info.tick_resolution_s;
        live.status().start_run(run_id, block.channels, block.tick_resolution_s);
        attach_live_twin(live.status(), a.db, p.info.experiment_id);
        last_seq = std::max<std::int64_t>(-1, p.last_seq - kStartRows);
        spdlog::info("following sensor run {} of {} ({} channels)", run_id, a.db, block.channels.size());
      }
      for (;;) {  // everything committed since the last look
        db::SensorSampleChunk chunk =
            db::load_sensor_samples_after(*conn, run_id, block.channels.size(), last_seq, kMaxRowsPerRead);
        if (chunk.ticks.empty()) break;
        last_seq = chunk.last_seq;
        block.ticks = std::move(chunk.ticks);
        block.values_m = std::move(chunk.values_m);
        live.status().add_samples(block);
        if (block.ticks.size() < kMaxRowsPerRead) break;
      }
      monitor::RecorderHealth h;
      // 'running' with a live recorder is being recorded now; the recorder's own counters (what
      // it has read, its queue) live in its process: what is committed is what this one sees.
      h.state = p.status == db::RunStatus::running ? "following" : std::string(db::to_string(p.status));
      h.source = fmt::format("{} (run {}: {})", a.db, run_id, p.info.source_uri);
      h.run_id = run_id;
      h.samples_read = static_cast<std::uint64_t>(last_seq + 1);
      h.samples_stored = static_cast<std::uint64_t>(last_seq + 1);
      h.quarantined = p.quarantined;
      h.events = p.events;
      h.gaps = p.gaps;
      h.reconnects = p.reconnects;
      h.backpressure_events = p.backpressure_events;
      live.status().set_health(h);
      if (h.state != followed_state) {
        spdlog::info("run {}: {}", run_id, h.state);
        followed_state = h.state;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }, {{a.db, "--db"}});
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
}

}  // namespace

void add_monitor_command(CLI::App& root) {
  auto args = std::make_shared<MonitorArgs>();
  auto* cmd = root.add_subcommand("monitor", "serve the live page for a run another process records into the file "
                                             "(or the newest run); docs/monitor.md");
  add_db_option(cmd, args->db, "project SQLite file to watch (opened read-only)");
  cmd->add_option("--run", args->run, "the sensor run to watch (default: the newest, and each new one as it starts)");
  cmd->add_option("--duration-s", args->duration_s, "stop after this long (s; default: until SIGINT/SIGTERM)");
  add_serve_options(cmd, args->serve);
  cmd->callback([args] { run_monitor(*args); });
}

}  // namespace rigtwin::app
