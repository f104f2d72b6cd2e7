// `rigtwin daq record|runs|simulate` end to end: the real binary records from virtual: and
// replay: sources into a real SQLite file; a recorder killed with SIGKILL leaves a consistent
// file whose run the next start marks aborted; SIGTERM ends a run cleanly as aborted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iterator>
#include <optional>
#include <string>
#include <thread>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::vector<db::SensorRunSummary> runs_in(const std::filesystem::path& file) {
  db::Connection conn(file.string(), db::OpenMode::read_only);
  return db::list_sensor_runs(conn);
}

std::string integrity(const std::filesystem::path& file) {
  db::Connection conn(file.string(), db::OpenMode::read_only);
  auto st = conn.prepare("PRAGMA integrity_check");
  return st.step() ? st.column_text(0) : "";
}

/// Starts `rigtwin args...` without waiting; stdout/stderr to /dev/null.
pid_t spawn_cli(const std::vector<std::string>& args) { return spawn_rigtwin(args); }

/// Waits until the file holds a run with at least `ticks` committed rows; the summary, if so.
std::optional<db::SensorRunSummary> wait_for_ticks(const std::filesystem::path& file, std::uint64_t ticks,
                                                   std::chrono::milliseconds limit = 8000ms) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    if (!std::filesystem::exists(file)) continue;
    try {
      auto runs = runs_in(file);
      if (!runs.empty() && runs.back().tick_count >= ticks) return runs.back();
    } catch (const std::exception&) {  // the recorder may be creating the schema right now
    }
  }
  return std::nullopt;
}

/// "2026-12-14T05:08:14.123Z" -> seconds since the epoch.
double parse_utc(const std::string& iso) {
  std::tm tm{};
  strptime(iso.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  const double ms = iso.size() > 20 ? std::stod(iso.substr(19, iso.size() - 20)) : 0.0;
  return static_cast<double>(timegm(&tm)) + ms;
}

TEST(CliDaqRecord, VirtualRigIntoANewDatabase) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  auto r = run_cli({"daq", "record", "--source", "virtual:?table=top&rate_hz=2000&duration_s=1&seed=3", "--db",
                    dbfile.string(), "--json", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["samples"], 2000);
  EXPECT_EQ(j["values"], 6000);
  EXPECT_EQ(j["bad_lines"], 0);
  const auto runs = runs_in(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, db::RunStatus::complete);
  EXPECT_EQ(runs[0].tick_count, 2000u);
  EXPECT_EQ(runs[0].channels, (std::vector<std::string>{"top.x", "top.y", "top.z"}));
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto data = db::load_sensor_run(conn, runs[0].run_id);
  ASSERT_EQ(data.ticks.size(), 2000u);
  EXPECT_EQ(data.ticks[1], 500);  // 2 kHz in 1 µs ticks
  EXPECT_DOUBLE_EQ(data.info.tick_resolution_s, 1e-6);
  EXPECT_NE(data.info.metadata_json.find("axis.x.frequency_hz"), std::string::npos);
}

TEST(CliDaqRecord, ReplayWithBadLinesQuarantinesThemAndLogOutCopiesTheStream) {
  TempDir dir;
  const auto log = dir.path / "bad.csv";
  std::ofstream(log) << "# rig: test\n# sample_rate_hz: 1000\ntime_s,top.z_mm,middle.z_mm\n"
                        "0.000,0.1,0.2\n0.001,0.1,0.2\n0.002,0.1\n0.003,nan,0.2\n0.004,0.1,0.2x\n"
                        "0.005,0.1,0.2\n0.0045,0.1,0.2\n0.006,,0.2\n0.007,0.1,0.2\n";
  const auto dbfile = dir.path / "rig.db";
  const auto copy = dir.path / "copy.csv";
  auto r = run_cli({"daq", "record", "--source", "replay:" + log.string(), "--db", dbfile.string(), "--log-out",
                    copy.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["samples"], 5);
  EXPECT_EQ(j["bad_lines"], 4);
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto lines = db::load_quarantined_lines(conn, j["run_id"].get<std::int64_t>());
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].line_number, 6);
  EXPECT_EQ(lines[0].raw, "0.002,0.1");
  EXPECT_NE(lines[0].reason.find("truncated"), std::string::npos);
  EXPECT_EQ(lines[1].line_number, 7);
  EXPECT_NE(lines[1].reason.find("non-finite"), std::string::npos);
  EXPECT_EQ(lines[3].line_number, 10);
  EXPECT_NE(lines[3].reason.find("backwards"), std::string::npos);
  const auto events = db::load_sensor_run_events(conn, j["run_id"].get<std::int64_t>());
  bool out_of_order = false, gap = false;
  for (const auto& e : events) {
    out_of_order = out_of_order || e.kind == "out_of_order";
    gap = gap || e.kind == "gap";
  }
  EXPECT_TRUE(out_of_order);
  EXPECT_TRUE(gap);  // rows 0.002-0.004 were all bad: 3 ms without a sample at 1 kHz
  const auto data = db::load_sensor_run(conn, j["run_id"].get<std::int64_t>());
  EXPECT_TRUE(std::isnan(data.values_m[2 * 3]));  // the empty field of row 0.006
  EXPECT_EQ(data.status, db::RunStatus::complete);
  // --log-out: the good rows, replayable.
  std::ifstream in(copy);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("time_s,top.z_mm,middle.z_mm\n0.000000,0.1,0.2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0.006000,,0.2\n"), std::string::npos) << text;
  // daq runs lists it.
  auto list = run_cli({"daq", "runs", "--db", dbfile.string(), "--json"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const auto lj = json::parse(list.out);
  ASSERT_EQ(lj.size(), 1u);
  EXPECT_EQ(lj[0]["bad_lines"], 4);
  EXPECT_EQ(lj[0]["status"], "complete");
}

TEST(CliDaqRecord, DurationCutsTheStreamAndBadInputWritesNothing) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  auto r = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&rate_hz=1000&duration_s=5", "--duration-s",
                    "0.25", "--db", dbfile.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["samples"], 250);
  EXPECT_EQ(json::parse(r.out)["status"], "complete");

  const auto other = dir.path / "other.db";
  auto bad = run_cli({"daq", "record", "--source", "virtual:?fx=fast", "--db", other.string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("virtual:?fx"), std::string::npos) << bad.err;
  const auto header = dir.path / "header.csv";
  std::ofstream(header) << "time_s,top.x_mm,top.q_mm\n0,1,2\n";
  auto badh = run_cli({"daq", "record", "--source", "replay:" + header.string(), "--db", other.string()});
  EXPECT_EQ(badh.exit_code, 2);
  EXPECT_NE(badh.err.find(header.string() + ":1"), std::string::npos) << badh.err;
  EXPECT_NE(badh.err.find("top.q_mm"), std::string::npos) << badh.err;
  EXPECT_FALSE(std::filesystem::exists(other));
  auto neg = run_cli({"daq", "record", "--source", "virtual:", "--duration-s", "-1", "--db", other.string()});
  EXPECT_EQ(neg.exit_code, 2);
}

TEST(CliDaqRecord, KillMinus9LeavesAConsistentFileAndTheNextStartMarksTheRunAborted) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const double rate_hz = 2000;
  const pid_t child = spawn_cli({"daq", "record", "--source", "virtual:?table=top&rate_hz=2000&duration_s=60&speed=1",
                                 "--db", dbfile.string(), "--quiet"});
  ASSERT_GT(child, 0);
  const auto first = wait_for_ticks(dbfile, 400);  // 0.2 s committed
  ASSERT_TRUE(first) << "the recorder never committed a batch";
  std::this_thread::sleep_for(500ms);
  const auto killed_at = std::chrono::system_clock::now();
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  EXPECT_EQ(integrity(dbfile), "ok");
  auto runs = runs_in(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, db::RunStatus::running);  // nobody has told it yet
  EXPECT_GE(runs[0].tick_count, first->tick_count);
  // Lost data: the stream (paced at real time since the run was created) minus what was
  // committed. The issue allows one batch (0.25 s); 0.1 s more for the child's pacing and
  // scheduling on a loaded 2-core machine.
  const double elapsed_s =
      std::chrono::duration<double>(killed_at.time_since_epoch()).count() - parse_utc(runs[0].started_at);
  const double stored_s = static_cast<double>(runs[0].tick_count) / rate_hz;
  EXPECT_LE(elapsed_s - stored_s, 0.35) << "elapsed " << elapsed_s << " s, stored " << stored_s << " s";
  {
    db::Connection conn(dbfile.string(), db::OpenMode::read_only);
    const auto data = db::load_sensor_run(conn, runs[0].run_id);  // readable, every row whole
    EXPECT_EQ(data.ticks.size(), runs[0].tick_count);
    EXPECT_EQ(data.values_m.size(), 3 * data.ticks.size());
  }

  auto next = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.1", "--db", dbfile.string(),
                       "--json", "--quiet"});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_EQ(json::parse(next.out)["stale_runs_aborted"], 1);
  runs = runs_in(dbfile);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, db::RunStatus::aborted);
  EXPECT_EQ(runs[1].status, db::RunStatus::complete);
}

TEST(CliDaqRecord, SigtermFlushesAndEndsTheRunAborted) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const pid_t child = spawn_cli({"daq", "record", "--source", "virtual:?channels=top.z&rate_hz=1000&duration_s=60&speed=1",
                                 "--db", dbfile.string()});
  ASSERT_GT(child, 0);
  ASSERT_TRUE(wait_for_ticks(dbfile, 100));
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  const auto runs = runs_in(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, db::RunStatus::aborted);
  EXPECT_FALSE(runs[0].ended_at.empty());
  EXPECT_GE(runs[0].tick_count, 100u);
}

TEST(CliDaqSimulate, WritesALogThatReplays) {
  TempDir dir;
  const auto out = dir.path / "sim.csv";
  auto r = run_cli({"daq", "simulate", "--source", "virtual:?table=middle&rate_hz=1000&duration_s=0.5", "--out",
                    out.string(), "--start-time", "2026-01-01T00:00:00Z", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["samples"], 500);
  std::ifstream in(out);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "# rig: virtual");
  const auto dbfile = dir.path / "rig.db";
  auto rec = run_cli({"daq", "record", "--source", "replay:" + out.string(), "--db", dbfile.string(), "--json"});
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  EXPECT_EQ(json::parse(rec.out)["samples"], 500);
  auto bad = run_cli({"daq", "simulate", "--source", "tcp:127.0.0.1:1", "--out", out.string()});
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
}  // namespace rigtwin::test
