// The live monitor behind --serve (see live_monitor.hpp).
#include "live_monitor.hpp"

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <filesystem>

#include "cli_util.hpp"
#include "db_cli.hpp"
#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/twin/calibrated_surrogate.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/monitor/page.hpp"

namespace rigtwin::app {

void add_serve_options(CLI::App* cmd, ServeFlags& f) {
  cmd->add_option("--serve", f.serve, "serve the live page and /api/status on [ADDR:]PORT (127.0.0.1 unless an "
                                      "address is given; any other address needs --token). docs/monitor.md");
  f.token_option = cmd->add_option("--token", f.token, "require this token on every request (alone: a random one, "
                                                       "printed with the page's URL)")
                       ->expected(0, 1);
  cmd->add_option("--fit-window-s", f.fit_window_s, "the live sine fit's window (s, default 2)");
}

namespace {

/// The live prediction: the largest fitted amplitude among the channels of the experiment's
/// table (the one its container sits on) gives the condition (A_mm, f_hz), as `rigtwin
/// calibrate` took each experiment's condition from that table's largest moving axis
/// (twin::measured_vibration).
nlohmann::json live_prediction(const twin::CalibratedSurrogate& surrogate, const db::CalibrationRecord& cal,
                               const std::vector<double>& durations_s, const std::string& table,
                               const nlohmann::json& channels) {
  const nlohmann::json* best = nullptr;
  for (const auto& c : channels) {
    if (!c.value("ok", false) || c.value("name", "").rfind(table + ".", 0) != 0) continue;
    if (best == nullptr || c["amplitude_mm"].get<double>() > (*best)["amplitude_mm"].get<double>()) best = &c;
  }
  if (best == nullptr) {
    return {{"available", false},
            {"calibration_id", cal.id},
            {"note", fmt::format("waiting for a fitted vibration of the {} table (the experiment's)", table)}};
  }
  const double a_mm = (*best)["amplitude_mm"], f_hz = (*best)["frequency_hz"];
  const twin::CalibratedPrediction p = surrogate.predict({a_mm, f_hz});
  double duration_s = std::numeric_limits<double>::quiet_NaN();
  for (double d : durations_s) {
    if (std::isfinite(d)) duration_s = std::isfinite(duration_s) ? std::max(duration_s, d) : d;
  }
  std::string names;
  for (const auto& prm : cal.parameters) names += (names.empty() ? "" : ", ") + prm.name;
  nlohmann::json j = {{"available", true},
                      {"packing_density", p.value},
                      {"packing_density_u", p.u},
                      {"u_parameters", p.u_parameters},
                      {"u_surrogate", p.u_surrogate},
                      {"u_bed", p.u_bed},
                      {"u_twin", p.u_twin},
                      {"calibration_id", cal.id},
                      {"amplitude_mm", a_mm},
                      {"frequency_hz", f_hz},
                      {"channel", (*best)["name"]},
                      {"duration_s", std::isfinite(duration_s) ? nlohmann::json(duration_s) : nlohmann::json()},
                      {"extrapolated", p.extrapolated}};
  j["description"] = fmt::format("calibration {} ({}) at A = {:.3f} mm, f = {:.2f} Hz ({}){}{}", cal.id, names, a_mm,
                                 f_hz, (*best)["name"].get<std::string>(),
                                 std::isfinite(duration_s) ? fmt::format(", after {:.0f} s of vibration", duration_s) : "",
                                 p.extrapolated ? "; extrapolated: " + p.note : "");
  if (p.extrapolated) j["note"] = p.note;
  return j;
}

}  // namespace

void attach_live_twin(monitor::LiveStatus& status, const std::string& db_file, std::optional<std::int64_t> experiment_id) {
  const auto note = [&](std::string text) {
    status.set_twin_function({});
    status.set_twin({{"available", false}, {"note", std::move(text)}});
  };
  if (!experiment_id) {
    return note("no experiment given (--experiment): the live twin needs the experiment's powder and its active "
                "calibration");
  }
  if (!std::filesystem::exists(db_file)) return note("the project file does not exist yet: no calibration to use");
  try {
    auto conn = open_db_for_read(db_file);
    const db::Experiment e = db::get_experiment(conn, *experiment_id);
    const auto cal = db::active_calibration(conn, e.powder_id);
    if (!cal) {
      return note(fmt::format("experiment {}'s powder has no active calibration: run `rigtwin calibrate` on its "
                              "experiments to have a live prediction here",
                              *experiment_id));
    }
    const twin::CalibrationDesign design = twin::calibration_design(conn, *cal);
    if (design.condition_names != std::vector<std::string>{"amplitude_mm", "frequency_hz"}) {
      return note(fmt::format("calibration {} is over conditions this monitor cannot measure", cal->id));
    }
    auto surrogate = std::make_shared<const twin::CalibratedSurrogate>(design);
    spdlog::info("live twin: calibration {} of experiment {}'s powder ({} runs)", cal->id, *experiment_id,
                 design.thetas.size() * design.targets.size());
    status.set_twin_function([surrogate, rec = *cal, durations = design.durations_s,
                              table = std::string(model::to_string(e.table))](const nlohmann::json& channels) {
      return live_prediction(*surrogate, rec, durations, table, channels);
    });
  } catch (const std::exception& ex) {
    note(std::string("no live twin: ") + ex.what());
  }
}

LiveMonitor::LiveMonitor(const ServeFlags& f, const std::string& source_label,
                         const std::function<void(monitor::LiveStatus&)>& before_serving)
    : mSource(source_label) {
  monitor::LiveStatusOptions so;
  if (!f.fit_window_s.empty()) {
    so.fit_window_s = require_positive(parse_number(f.fit_window_s, "--fit-window-s"), "--fit-window-s");
    if (so.fit_window_s > 600) throw InputError("--fit-window-s", fmt::format("at most 600 s, got {}", f.fit_window_s));
  }
  mStatus = std::make_unique<monitor::LiveStatus>(so);
  monitor::ServerOptions o;
  monitor::ServeAddress where;
  try {
    where = monitor::parse_serve_address(f.serve);
  } catch (const monitor::ServeError& e) {
    throw InputError("--serve", e.what());
  }
  o.address = where.address;
  o.port = where.port;
  const bool token_given = f.token_option != nullptr && f.token_option->count() > 0;
  if (token_given) {
    o.token = f.token.empty() ? monitor::random_token() : f.token;
    try {
      monitor::check_token(o.token);
    } catch (const monitor::ServeError& e) {
      throw InputError("--token", e.what());
    }
  } else if (!monitor::is_loopback_address(o.address)) {
    throw InputError("--serve", fmt::format("{} is not a loopback address: anyone who can reach it could watch the "
                                            "rig, so it needs --token (alone for a random one)",
                                            o.address));
  }
  monitor::RecorderHealth h;
  h.source = mSource;
  mStatus->set_health(h);
  if (before_serving) before_serving(*mStatus);  // the first status served is already whole
  monitor::ServerContent content;
  content.page_html = monitor::page_html();
  monitor::LiveStatus* status = mStatus.get();
  content.status_json = [status] { return status->json(); };
  try {
    mServer = std::make_unique<monitor::Server>(o, std::move(content));
  } catch (const monitor::ServeError& e) {
    throw InputError("--serve", e.what());  // a port in use or not allowed: nothing recorded yet
  }
  // Always printed (also with --quiet): without it the page cannot be found, or its token known.
  std::fprintf(stderr, "rigtwin: live monitor at %s\n", mServer->url().c_str());
  std::fflush(stderr);
}

LiveMonitor::~LiveMonitor() {
  if (mServer) mServer->stop();
}

void LiveMonitor::on_run_started(std::int64_t run_id, const std::vector<daq::Channel>& channels, double tick_resolution_s) {
  mStatus->start_run(run_id, channels, tick_resolution_s);
}

void LiveMonitor::on_samples(const daq::SampleBlock& block, std::size_t rows) { mStatus->add_samples(block, rows); }

void LiveMonitor::set_health(const std::string& state, const record::RecordProgress& p) {
  monitor::RecorderHealth h;
  h.state = state;
  h.source = mSource;
  h.run_id = p.run_id;
  h.samples_read = p.samples_read;
  h.samples_stored = p.samples_stored;
  h.quarantined = p.bad_lines;
  h.events = p.events;
  h.gaps = p.gaps;
  h.reconnects = p.reconnects;
  h.backpressure_events = p.backpressure_events;
  h.read_paused_s = p.read_paused_s;
  h.queue_mib = static_cast<double>(p.queue_bytes) / (1 << 20);
  mStatus->set_health(h);
}

void LiveMonitor::on_progress(const record::RecordProgress& p) {
  // Ten or more reads a second; the page refreshes at 4 per second: every 50 ms is plenty.
  const auto now = std::chrono::steady_clock::now();
  if (now - mLastHealth < std::chrono::milliseconds(50)) return;
  mLastHealth = now;
  set_health(p.run_id == 0 ? "waiting" : "recording", p);
}

void LiveMonitor::on_finished(const std::string& status, const record::RecordProgress& p) { set_health(status, p); }

}  // namespace rigtwin::app
