// Load (issue 7): a nine-channel 5 kHz log replayed at maximum speed is recorded sample for
// sample (60 s here; the one-hour run is cli_load_long_test.cpp, label "long"), and two
// recorders writing one database at the same time neither corrupt nor abort each other.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "record_test_util.hpp"

namespace rigtwin::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

TEST(Load, SixtySecondsOfNineChannelsAt5kHzReplayedAtMaxSpeedKeepEverySample) {
  TempDir dir;
  const auto log = generate_log(dir.path / "minute.csv", 60.0);
  ASSERT_EQ(log.rows(), 300000u);
  const auto dbfile = dir.path / "rig.db";
  const auto [r, wall_s] = record_replay(log, dbfile);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["samples"], 300000);
  EXPECT_EQ(j["values"], 2700000);
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(expect_prefix_of(dbfile, j["run_id"].get<std::int64_t>(), log), 300000u);
  EXPECT_EQ(runs_of(dbfile).at(0).tick_count, 300000u);
  EXPECT_EQ(integrity_of(dbfile), "ok");
  std::printf("[ figures  ] 60 s x 9 ch x 5 kHz: 2 700 000 values recorded in %.2f s (%.0f rows/s)\n", wall_s,
              300000 / wall_s);
}

TEST(Load, TwoRecordersOnOneDatabaseAtOnceKeepBothRunsWholeAndAliveness) {
  TempDir dir;
  const auto log = generate_log(dir.path / "a.csv", 30.0);
  const auto log_b = generate_log(dir.path / "b.csv", 10.0);
  const auto dbfile = dir.path / "rig.db";
  const auto out_b = dir.path / "b.json", err_a = dir.path / "a.err", err_b = dir.path / "b.err";
  // A replays its 30 s log in real time, B runs 10 s of log flat out and starts while A records:
  // B must not take A's live run for a killed one, and both commit batches into one file
  // concurrently. B takes ~0.1 s in release and ~3 s under ASan; A is stopped by the operator's
  // SIGTERM once B has ended, so no pace has to outlast B on a loaded machine (a paced A of 6 s
  // did not, under ASan with four tests on two cores).
  const pid_t a = spawn_rigtwin({"daq", "record", "--source", "replay:" + log.file.string() + "?speed=1", "--db",
                                 dbfile.string(), "--quiet"}, {}, "/dev/null", err_a.string());
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  bool started = false;
  while (!started && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    try {
      const auto runs = runs_of(dbfile);
      started = !runs.empty() && runs[0].tick_count > 0;
    } catch (const std::exception&) {
    }
  }
  ASSERT_TRUE(started);
  const pid_t b = spawn_rigtwin({"daq", "record", "--source", "replay:" + log_b.file.string() + "?speed=max", "--db",
                                 dbfile.string(), "--json", "--quiet"}, {}, out_b.string(), err_b.string());
  const int rc_b = wait_exit(b);
  const auto runs_mid = runs_of(dbfile);
  ::kill(a, SIGTERM);
  const int rc_a = wait_exit(a);
  ASSERT_EQ(rc_b, 0) << slurp_file(err_b);
  ASSERT_EQ(runs_mid.size(), 2u);
  ASSERT_EQ(runs_mid[0].status, db::RunStatus::running) << "A ended (30 s of log in real time) before B did";
  EXPECT_EQ(rc_a, 128 + SIGTERM) << slurp_file(err_a);
  const auto jb = json::parse(slurp_file(out_b));
  EXPECT_EQ(jb["stale_runs_aborted"], 0);
  EXPECT_EQ(jb["samples"], log_b.rows());
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 2u);
  // A: stopped by request, so aborted, with every sample it read stored: an exact prefix of its
  // log, at least what it had when B ended, and no fewer than its own tick count says.
  EXPECT_EQ(runs[0].status, db::RunStatus::aborted);
  const std::size_t kept_a = expect_prefix_of(dbfile, runs[0].run_id, log);
  EXPECT_EQ(kept_a, runs[0].tick_count);
  EXPECT_GE(kept_a, runs_mid[0].tick_count);
  EXPECT_GT(kept_a, 0u);
  // B: complete, every row bit for bit.
  EXPECT_EQ(runs[1].status, db::RunStatus::complete);
  EXPECT_EQ(expect_prefix_of(dbfile, runs[1].run_id, log_b), log_b.rows());
  EXPECT_EQ(integrity_of(dbfile), "ok");
}

}  // namespace
}  // namespace rigtwin::test
