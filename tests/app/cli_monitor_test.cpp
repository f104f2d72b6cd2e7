// The live monitor end to end (issue 17): the real rigtwin binary serves its page and
// /api/status while `daq record --serve` records a replayed log with a known answer, and while
// `rigtwin monitor` follows another process's recording through the same SQLite file (WAL); the
// shown A and f agree with the log's within the estimator's u; and every bad input of the issue
// (a port in use, a public address without --token, a file with no runs ...) is one line naming
// the flag, exit 2, with nothing recorded.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "http_client.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "run_cli.hpp"
#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// The "# key: value" lines of a log written by `daq simulate` (the virtual rig's truth).
std::map<std::string, double> log_truth(const fs::path& log) {
  std::map<std::string, double> out;
  std::ifstream f(log);
  for (std::string line; std::getline(f, line) && line.rfind("# ", 0) == 0;) {
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    try {
      out[line.substr(2, colon - 2)] = std::stod(line.substr(colon + 2));
    } catch (const std::exception&) {  // a text value
    }
  }
  return out;
}

/// A 6 s, three-channel log with a known A, f and phase per axis, no ramps.
fs::path make_log(const fs::path& dir) {
  const fs::path log = dir / "known.csv";
  const auto r = run_cli({"daq", "simulate", "--source",
                          "virtual:?table=top&fx=30&fy=27&fz=33&ax_mm=0.4&ay_mm=0.3&az_mm=0.2&px_rad=0.3&py_rad=-1"
                          "&pz_rad=2&noise_mm=0.002&rate_hz=2000&duration_s=6&seed=5",
                          "--out", log.string(), "--start-time", "2026-12-21T00:00:00Z"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return log;
}

/// Waits for "live monitor at URL" on the child's stderr; the URL.
std::string wait_for_url(const fs::path& err_file, std::chrono::milliseconds limit = 10000ms) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string err = read_file(err_file);
    const std::size_t at = err.find("live monitor at ");
    if (at != std::string::npos && err.find('\n', at) != std::string::npos) {
      return err.substr(at + 16, err.find('\n', at) - at - 16);
    }
    std::this_thread::sleep_for(20ms);
  }
  return {};
}

std::optional<json> status_of(std::uint16_t port, const std::string& query = "") {
  const std::string r = get(port, "/api/status" + query);
  if (status_line(r) != "HTTP/1.1 200 OK") return std::nullopt;
  return json::parse(body_of(r), nullptr, false);
}

/// Polls /api/status until `done` holds (or the limit passes); the last status seen.
template <class Pred>
json poll_status(std::uint16_t port, Pred done, std::chrono::milliseconds limit = 15000ms, const std::string& query = "") {
  json last;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto s = status_of(port, query); s && !s->is_discarded()) {
      last = *s;
      if (done(last)) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  return last;
}

bool all_fitted(const json& s, double after_s) {
  if (!s.contains("channels") || s["channels"].size() != 3 || s["stream_time_s"].get<double>() < after_s) return false;
  for (const auto& c : s["channels"]) {
    if (!c["ok"].get<bool>()) return false;
  }
  return true;
}

/// Each channel's A and f within 4 u (plus the log's 0.1 um rounding) of the virtual rig's truth.
void expect_matches_truth(const json& s, const std::map<std::string, double>& truth) {
  for (const auto& c : s["channels"]) {
    const std::string name = c["name"];
    const std::string axis = name.substr(name.find('.') + 1);
    ASSERT_TRUE(truth.count(name + ".amplitude_mm")) << name;
    EXPECT_NEAR(c["amplitude_mm"].get<double>(), truth.at(name + ".amplitude_mm"),
                4 * c["amplitude_u_mm"].get<double>() + 1e-4)
        << c.dump();
    EXPECT_NEAR(c["frequency_hz"].get<double>(), truth.at("axis." + axis + ".frequency_hz"),
                4 * c["frequency_u_hz"].get<double>() + 1e-6)
        << c.dump();
    const double dphi = std::remainder(c["phase_rad"].get<double>() - truth.at("axis." + axis + ".phase_rad"), 2 * M_PI);
    EXPECT_LT(std::abs(dphi), 4 * c["phase_u_rad"].get<double>() + 1e-3) << c.dump();
  }
}

std::size_t runs_in(const fs::path& db_file) {
  if (!fs::exists(db_file)) return 0;
  db::Connection conn(db_file.string(), db::OpenMode::read_only);
  return db::list_sensor_runs(conn).size();
}

TEST(CliMonitor, RecordServesThePageAndTheRollingFitOfAKnownLog) {
  TempDir dir;
  const fs::path log = make_log(dir.path);
  const auto truth = log_truth(log);
  const fs::path db_file = dir.path / "rig.sqlite", err = dir.path / "err.txt";
  const pid_t pid = spawn_rigtwin({"daq", "record", "--source", "replay:" + log.string() + "?speed=1", "--db",
                                   db_file.string(), "--serve", "127.0.0.1:0", "--quiet"},
                                  {}, "/dev/null", err.string());
  const std::string url = wait_for_url(err);
  ASSERT_FALSE(url.empty()) << read_file(err);
  const std::uint16_t port = port_of_url(url);
  ASSERT_GT(port, 0) << url;

  const std::string page = get(port, "/");
  EXPECT_EQ(status_line(page), "HTTP/1.1 200 OK");
  EXPECT_NE(page.find("Chart.js v3.9.1"), std::string::npos);

  // Three seconds in, the 2 s window is full of steady signal.
  const json s = poll_status(port, [](const json& j) { return all_fitted(j, 3.0); });
  ASSERT_TRUE(all_fitted(s, 3.0)) << s.dump().substr(0, 2000);
  EXPECT_EQ(s["state"], "recording");
  EXPECT_GT(s["samples_stored"].get<std::uint64_t>(), 0U);
  EXPECT_LE(s["samples_stored"].get<std::uint64_t>(), s["samples_read"].get<std::uint64_t>());
  EXPECT_EQ(s["quarantined"], 0);
  EXPECT_EQ(s["twin"]["available"], false);
  EXPECT_NE(s["twin"]["note"].get<std::string>().find("--experiment"), std::string::npos);
  expect_matches_truth(s, truth);
  EXPECT_EQ(s["trace"]["channels"].size(), 3U);
  EXPECT_FALSE(s["trace"]["channels"][0]["y_mm"].empty());

  // The event stream pushes several updates a second (4 by default), each a whole status.
  Client c(port, 3000ms);
  ASSERT_TRUE(c.send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n"));
  const std::string events = c.read_until("\n\n", 4);
  EXPECT_GE(Client::occurrences(events, "\"schema\":\"rigtwin.monitor.status/1\""), 3) << events.substr(0, 500);

  EXPECT_EQ(wait_exit(pid), 0) << read_file(err);
  EXPECT_EQ(runs_in(db_file), 1U);
}

TEST(CliMonitor, MonitorFollowsARunAnotherProcessRecords) {
  TempDir dir;
  const fs::path log = make_log(dir.path);
  const auto truth = log_truth(log);
  const fs::path db_file = dir.path / "rig.sqlite", err = dir.path / "err.txt";
  const pid_t recorder = spawn_rigtwin({"daq", "record", "--source", "replay:" + log.string() + "?speed=1", "--db",
                                        db_file.string(), "--quiet"});
  // Wait for the run to exist, then watch it from a second process.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      if (runs_in(db_file) > 0) break;
    } catch (const std::exception&) {  // the schema is being created right now
    }
    std::this_thread::sleep_for(20ms);
  }
  const pid_t monitor = spawn_rigtwin({"monitor", "--db", db_file.string(), "--serve", "127.0.0.1:0", "--duration-s", "60"},
                                      {}, "/dev/null", err.string());
  const std::string url = wait_for_url(err);
  ASSERT_FALSE(url.empty()) << read_file(err);
  const std::uint16_t port = port_of_url(url);
  const json s = poll_status(port, [](const json& j) { return all_fitted(j, 3.0); });
  ASSERT_TRUE(all_fitted(s, 3.0)) << s.dump().substr(0, 2000);
  EXPECT_EQ(s["state"], "following");
  EXPECT_EQ(s["run_id"], 1);
  expect_matches_truth(s, truth);

  EXPECT_EQ(wait_exit(recorder), 0);
  const json end = poll_status(port, [](const json& j) { return j.value("state", "") == "complete"; });
  EXPECT_EQ(end["state"], "complete");
  EXPECT_EQ(end["samples_stored"], 12000);  // 6 s at 2 kHz: every committed row seen
  ::kill(monitor, SIGTERM);
  EXPECT_EQ(wait_exit(monitor), 0) << read_file(err);
}

TEST(CliMonitor, ATokenIsRequiredOnEveryRequestWhenGiven) {
  TempDir dir;
  const fs::path db_file = dir.path / "rig.sqlite", err = dir.path / "err.txt";
  const pid_t pid = spawn_rigtwin({"daq", "record", "--source", "virtual:?table=top&duration_s=4&speed=1", "--db",
                                   db_file.string(), "--serve", "127.0.0.1:0", "--token", "--quiet"},
                                  {}, "/dev/null", err.string());
  const std::string url = wait_for_url(err);
  ASSERT_NE(url.find("?token="), std::string::npos) << url;  // a random one, printed with the URL
  const std::string token = url.substr(url.find("?token=") + 7);
  EXPECT_EQ(token.size(), 32U);
  const std::uint16_t port = port_of_url(url);
  EXPECT_EQ(status_line(get(port, "/api/status")), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status_line(get(port, "/api/status?token=wrong-token-0123456789")), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status_line(get(port, "/api/status?token=" + token)), "HTTP/1.1 200 OK");
  EXPECT_EQ(wait_exit(pid), 0);
}

TEST(CliMonitor, BadServeInputIsOneLineNamingTheFlagAndNothingIsRecorded) {
  TempDir dir;
  const fs::path db_file = dir.path / "rig.sqlite";
  const LoopbackListener holder;  // a port in use: another socket holds it
  ASSERT_GT(holder.port(), 0);
  const std::string used = std::to_string(holder.port());
  const std::vector<std::string> record = {"daq", "record", "--source", "virtual:?duration_s=1", "--db", db_file.string()};
  struct Case {
    std::vector<std::string> extra;
    std::string flag;
  };
  const std::vector<Case> cases = {
      {{"--serve", "127.0.0.1:" + used}, "--serve"},                 // in use
      {{"--serve", "0.0.0.0:0"}, "--serve"},                         // public without --token
      {{"--serve", "localhost:8080"}, "--serve"},                    // a name, not an address
      {{"--serve", "127.0.0.1:70000"}, "--serve"},                   // no such port
      {{"--serve", "::1:8080"}, "--serve"},                          // IPv6 without brackets
      {{"--serve", "127.0.0.1:0", "--token", "short"}, "--token"},   // too short a token
      {{"--token", "0123456789abcdef0123"}, "--serve"},              // --token without --serve
      {{"--serve", "127.0.0.1:0", "--fit-window-s", "0"}, "--fit-window-s"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(with(record, c.extra));
    EXPECT_EQ(r.exit_code, 2) << c.extra[1] << ": " << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(runs_in(db_file), 0U) << c.extra[1];
  }
  // Binding a port below 1024 needs privileges CI has (root) and a lab PC does not: not tested.
}

TEST(CliMonitor, MonitorOnAFileWithoutRunsOrWithoutAFileIsExitTwo) {
  TempDir dir;
  const fs::path empty = dir.path / "empty.sqlite";
  { db::Connection conn = db::open_database(empty.string(), db::OpenMode::read_write_create); }
  struct Case {
    std::vector<std::string> args;
    std::string flag, says;
  };
  const std::vector<Case> cases = {
      {{"monitor", "--db", empty.string(), "--serve", "127.0.0.1:0"}, "--db", "no sensor runs"},
      {{"monitor", "--db", (dir.path / "none.sqlite").string(), "--serve", "127.0.0.1:0"}, "--db", "does not exist"},
      {{"monitor", "--db", empty.string()}, "--serve", "PORT"},
      {{"monitor", "--db", empty.string(), "--serve", "127.0.0.1:0", "--run", "x"}, "--run", ""},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("live monitor at"), std::string::npos) << "no port opened for bad input: " << r.err;
  }
  // A file with a run, and an unknown --run.
  const fs::path one = dir.path / "one.sqlite";
  ASSERT_EQ(run_cli({"daq", "record", "--source", "virtual:?duration_s=0.2", "--db", one.string(), "--quiet"}).exit_code, 0);
  const auto r = run_cli({"monitor", "--db", one.string(), "--run", "99", "--serve", "127.0.0.1:0"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("99"), std::string::npos) << r.err;
}

/// A calibration of friction on two experiments at 0.2 and 0.6 mm, both at 18.816 Hz (so the
/// frequency is no input of the surrogate; the recording's 19.2 Hz is within the 5 % such a
/// condition allows), whose design follows a known law rho = 0.60 + 0.05 A_mm - 0.06 mu, stored
/// as the powder's active calibration.
std::int64_t store_linear_calibration(const std::string& file) {
  db::Connection conn = db::open_database(file);
  const std::int64_t second = add_twin_experiment(conn, "steel300", "c30", 0.033);
  const auto powder = db::find_powder(conn, "steel300");
  const auto law = [](double a_mm, double mu) { return 0.60 + 0.05 * a_mm - 0.06 * mu; };
  const std::vector<double> a_mm = {0.2, 0.6};
  json design = json::array();
  for (int i = 0; i < 8; ++i) {
    const double mu = 0.05 + 0.75 * (i + 0.5) / 8.0;
    json preds = json::array();
    for (const double a : a_mm) preds.push_back({{"value", law(a, mu)}, {"u", 0.003}, {"u_random", 0.003}, {"fallback", true}});
    design.push_back({{"theta", {mu}}, {"predictions", preds}});
  }
  db::CalibrationRecord r;
  r.powder_id = powder->id;
  r.code_version = "0.1.0+gtest";
  r.parameters = {{"friction", "1", 0.05, 0.8, 0.30, 0.02, 0.28, 0.32, 0.26, 0.34}};
  r.experiments = {{1, law(0.2, 0.3), 0.004, law(0.2, 0.3), 0.004, 0.0}, {second, law(0.6, 0.3), 0.004, law(0.6, 0.3), 0.004, 0.0}};
  r.summary_json = json{{"correlation", {{1.0}}},
                        {"design", design},
                        {"design_seed", 3},
                        {"condition_names", {"amplitude_mm", "frequency_hz"}},
                        {"targets", {{{"experiment_id", 1}, {"condition", {0.2, 18.816}}},
                                     {{"experiment_id", second}, {"condition", {0.6, 18.816}}}}}}
                       .dump();
  return db::insert_calibration(conn, r);
}

TEST(CliMonitor, TheLiveTwinPredictsFromThePowdersActiveCalibration) {
  TempDir dir;
  const std::string file = (dir.path / "lab.sqlite").string();
  make_twin_lab(file);
  const fs::path err = dir.path / "err.txt";
  const std::vector<std::string> rec = {"daq", "record", "--db", file, "--experiment", "1", "--quiet", "--source",
                                        "virtual:?channels=top.x,top.z&fx=20&fz=20&ax_mm=0.4&az_mm=0.25&noise_mm=0.002"
                                        "&rate_hz=2000&duration_s=6&speed=1&seed=4",
                                        "--serve", "127.0.0.1:0"};
  {  // No calibration yet: a note that says how to get one.
    const pid_t pid = spawn_rigtwin(rec, {}, "/dev/null", err.string());
    const std::uint16_t port = port_of_url(wait_for_url(err));
    const json s = poll_status(port, [](const json& j) { return j.contains("twin"); });
    EXPECT_EQ(s["twin"]["available"], false);
    EXPECT_NE(s["twin"]["note"].get<std::string>().find("rigtwin calibrate"), std::string::npos) << s["twin"].dump();
    ::kill(pid, SIGTERM);
    EXPECT_EQ(wait_exit(pid), 128 + SIGTERM);
  }
  const std::int64_t cal = store_linear_calibration(file);
  const fs::path err2 = dir.path / "err2.txt";  // a file of its own: never the first run's URL
  const pid_t pid = spawn_rigtwin(rec, {}, "/dev/null", err2.string());
  const std::uint16_t port = port_of_url(wait_for_url(err2));
  ASSERT_GT(port, 0) << read_file(err2);
  const json s = poll_status(port, [](const json& j) {
    return j.contains("twin") && j["twin"].value("available", false) && j["stream_time_s"].get<double>() > 2.5;
  });
  const json& t = s["twin"];
  ASSERT_TRUE(t.value("available", false)) << t.dump();
  EXPECT_EQ(t["calibration_id"], cal);
  EXPECT_EQ(t["channel"], "top.x");  // the larger amplitude, as calibrate takes the largest axis
  EXPECT_NEAR(t["amplitude_mm"].get<double>(), 0.4, 0.01);
  EXPECT_FALSE(t["extrapolated"].get<bool>()) << t.dump();
  // The law at the measured amplitude and the posterior's friction: 0.60 + 0.05 x 0.4 - 0.06 x 0.3.
  const double expected = 0.60 + 0.05 * t["amplitude_mm"].get<double>() - 0.06 * 0.30;
  EXPECT_GT(t["packing_density_u"].get<double>(), 0.0);
  EXPECT_NEAR(t["packing_density"].get<double>(), expected, 3 * t["packing_density_u"].get<double>()) << t.dump();
  EXPECT_LT(t["packing_density_u"].get<double>(), 0.01) << t.dump();
  EXPECT_NE(t["description"].get<std::string>().find("calibration " + std::to_string(cal)), std::string::npos);
  std::printf("[ figures  ] live twin: %.4f +- %.4f (law %.4f; u_parameters %.4f, u_surrogate %.4f, u_bed %.4f, "
              "u_twin %.4f) at A %.4f mm, f %.3f Hz\n",
              t["packing_density"].get<double>(), t["packing_density_u"].get<double>(), expected,
              t["u_parameters"].get<double>(), t["u_surrogate"].get<double>(), t["u_bed"].get<double>(),
              t["u_twin"].get<double>(), t["amplitude_mm"].get<double>(), t["frequency_hz"].get<double>());
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 128 + SIGTERM);
}

}  // namespace
}  // namespace rigtwin::test
