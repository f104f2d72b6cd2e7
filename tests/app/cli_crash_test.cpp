// Crash safety (issue 7): `rigtwin daq record` and `rigtwin experiment add` killed with SIGKILL
// at random moments, the recorder also with five live-monitor clients connected (issue 17). After every kill the file opens, passes PRAGMA integrity_check, holds every
// sample up to the last committed batch (an exact prefix of the source log: no hole, no
// duplicate, bit-identical values), and the next recorder marks the killed run aborted.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "http_client.hpp"
#include "record_test_util.hpp"

namespace rigtwin::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Five live-monitor clients on a recorder's event stream (issue 17: "killing the recorder with
/// SIGKILL while clients are connected loses nothing committed"), connected once it prints its URL.
struct MonitorClients {
  std::vector<std::unique_ptr<Client>> clients;
  MonitorClients(const std::filesystem::path& err_file, int n) {
    const auto deadline = Clock::now() + 10s;
    std::uint16_t port = 0;
    while (port == 0 && Clock::now() < deadline) {
      std::ifstream f(err_file);
      const std::string err{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
      const std::size_t at = err.find("live monitor at ");
      if (at != std::string::npos && err.find('\n', at) != std::string::npos) port = port_of_url(err.substr(at + 16));
      if (port == 0) std::this_thread::sleep_for(5ms);
    }
    EXPECT_GT(port, 0) << "no monitor URL";
    for (int i = 0; i < n && port > 0; ++i) {
      clients.push_back(std::make_unique<Client>(port, 200ms));
      clients.back()->send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
    }
  }
};

/// `kills` SIGKILLs of `daq record` at random moments, with `clients` live-monitor clients
/// connected to it (0: no --serve).
void kill_recorder_at_random_moments(int kills_wanted, int clients) {
  TempDir dir;
  const auto log = generate_log(dir.path / "run.csv", 10.0);  // 50 000 rows x 9 channels
  const auto dbfile = dir.path / "rig.db";
  std::vector<std::string> args = {"daq", "record", "--source", "replay:" + log.file.string() + "?speed=max",
                                   "--db", dbfile.string(), "--quiet"};
  if (clients > 0) args.insert(args.end(), {"--serve", "127.0.0.1:0"});
  const auto err_file = dir.path / "err.txt";
  // Starts the recorder, with its clients when it serves; they stay connected until the kill.
  auto spawn = [&](std::unique_ptr<MonitorClients>& watchers) {
    const pid_t pid = spawn_rigtwin(args, {}, "/dev/null", err_file.string());
    if (clients > 0) watchers = std::make_unique<MonitorClients>(err_file, clients);
    return pid;
  };
  std::unique_ptr<MonitorClients> watchers;
  // One undisturbed run first: how long a whole replay takes on this machine bounds the kill times.
  const auto t0 = Clock::now();
  ASSERT_EQ(wait_exit(spawn(watchers)), 0);
  double full_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_EQ(expect_prefix_of(dbfile, 1, log), log.rows());

  std::mt19937 rng(20260107);
  std::uniform_real_distribution<double> at(0.0, 0.95 * full_s);
  int kills = 0, finished_first = 0, left_running = 0;
  std::size_t samples_checked = log.rows();
  while (kills < kills_wanted) {
    ASSERT_LT(finished_first, 20) << "the recorder keeps finishing before the kill (whole run " << full_s << " s)";
    const pid_t child = spawn(watchers);
    const double pause_s = at(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(pause_s));
    // The kill can lose the race: the recorder may end between the last look and the signal (a
    // zombie takes the signal and still reports exit 0). Such a run is not a kill, it finished
    // first; CI under ASan met exactly this (stop 11).
    ::kill(child, SIGKILL);
    const int rc = wait_exit(child);
    if (rc == 0) {
      ++finished_first;
      // The first run was slow (a loaded machine): a whole run takes at most pause_s, aim inside it.
      full_s = std::min(full_s, pause_s);
      at = std::uniform_real_distribution<double>(0.0, 0.95 * full_s);
      const auto whole = runs_of(dbfile).back();
      ASSERT_EQ(whole.status, db::RunStatus::complete);
      ASSERT_EQ(expect_prefix_of(dbfile, whole.run_id, log), log.rows());
      samples_checked += log.rows();
      continue;
    }
    ASSERT_EQ(rc, 128 + SIGKILL);
    ++kills;
    ASSERT_EQ(integrity_of(dbfile), "ok") << "after kill " << kills;
    const auto runs = runs_of(dbfile);
    // Every earlier run killed is aborted now: the recorder just killed marked them at its start
    // (unless it was killed before getting there; the final run below checks those).
    const auto& last = runs.back();
    if (last.status == db::RunStatus::running) {
      ++left_running;
      samples_checked += expect_prefix_of(dbfile, last.run_id, log);
    }
  }
  // The next start marks every run left 'running' as aborted, and records a whole run again.
  std::vector<std::int64_t> running;
  for (const auto& r : runs_of(dbfile)) {
    if (r.status == db::RunStatus::running) running.push_back(r.run_id);
  }
  EXPECT_GE(left_running, kills_wanted / 2) << "most kills should land while samples are being written";
  const auto final_run = run_cli({"daq", "record", "--source", "replay:" + log.file.string(), "--db", dbfile.string(),
                                  "--json", "--quiet"});
  ASSERT_EQ(final_run.exit_code, 0) << final_run.err;
  const auto j = nlohmann::json::parse(final_run.out);
  EXPECT_EQ(j["stale_runs_aborted"], running.size());
  EXPECT_EQ(j["samples"], log.rows());
  const auto runs = runs_of(dbfile);
  for (const auto id : running) {
    EXPECT_EQ(runs[static_cast<std::size_t>(id - 1)].status, db::RunStatus::aborted) << "run " << id;
    samples_checked += expect_prefix_of(dbfile, id, log);
  }
  EXPECT_EQ(runs.back().status, db::RunStatus::complete);
  samples_checked += expect_prefix_of(dbfile, runs.back().run_id, log);
  EXPECT_EQ(integrity_of(dbfile), "ok");
  ::testing::Test::RecordProperty("kills", kills);
  ::testing::Test::RecordProperty("samples_checked", static_cast<int>(samples_checked));
  ::testing::Test::RecordProperty("finished_before_the_kill", finished_first);
  std::printf("[ figures  ] daq record (%d monitor clients): %d SIGKILLs (%d runs left running, %d finished before the kill), %zu samples "
              "x 9 compared bit for bit, whole replay %.2f s\n", clients, kills, left_running, finished_first, samples_checked,
              full_s);
}

TEST(CrashSafety, DaqRecordKilledAtTwentyRandomMomentsLosesNothingCommitted) { kill_recorder_at_random_moments(20, 0); }

TEST(CrashSafety, DaqRecordServingFiveClientsKilledAtRandomMomentsLosesNothingCommitted) {
  kill_recorder_at_random_moments(10, 5);
}

TEST(CrashSafety, ExperimentAddKilledAtTwentyRandomMomentsLeavesOnlyWholeExperiments) {
  TempDir dir;
  const auto db = (dir.path / "lab.db").string();
  ASSERT_EQ(run_cli({"powder", "add", "--db", db, "--name", "p", "--material", "316L", "--psd", "mono",
                     "--diameter-um", "30"}).exit_code, 0);
  ASSERT_EQ(run_cli({"container", "add", "--db", db, "--name", "c", "--diameter-mm", "50", "--height-mm", "100"})
                .exit_code, 0);
  const std::vector<std::string> add = {"experiment", "add", "--db", db, "--powder", "p", "--container", "c",
                                        "--mass-g", "500", "--heights-before-mm",
                                        "52.1,51.8,52.4,52.0,51.9,52.3,52.2,51.7,52.0,52.1",
                                        "--heights-after-mm", "46.0,46.2,45.9,46.1,46.3,45.8,46.0,46.1,46.2,45.9",
                                        "--duration-s", "600"};
  const auto t0 = Clock::now();
  ASSERT_EQ(run_cli(add).exit_code, 0);
  const double one_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(0.0, 1.2 * one_s);
  int kills = 0, completed = 1, tries = 0;
  while (kills < 20) {
    ASSERT_LT(++tries, 400) << "could not land 20 kills (one add takes " << one_s << " s)";
    const pid_t child = spawn_rigtwin(add);
    std::this_thread::sleep_for(std::chrono::duration<double>(at(rng)));
    ::kill(child, SIGKILL);
    const int rc = wait_exit(child);
    if (rc == 0) {
      ++completed;
      continue;
    }
    ASSERT_EQ(rc, 128 + SIGKILL);
    ++kills;
    ASSERT_EQ(integrity_of(db), "ok") << "after kill " << kills;
  }
  db::Connection conn(db, db::OpenMode::read_only);
  auto scalar = [&](const char* sql) {
    auto st = conn.prepare(sql);
    st.step();
    return st.column_int64(0);
  };
  const auto n = scalar("SELECT count(*) FROM experiments");
  EXPECT_GE(n, completed);  // a kill after the commit but before exit still leaves it whole
  EXPECT_LE(n, completed + kills);
  EXPECT_EQ(scalar("SELECT count(*) FROM height_readings"), 20 * n);
  EXPECT_EQ(scalar("SELECT count(*) FROM experiment_densities"), 2 * n);
  EXPECT_EQ(scalar("SELECT count(*) FROM experiments e WHERE (SELECT count(*) FROM height_readings h "
                   "WHERE h.experiment_id = e.id) <> 20"), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM pragma_foreign_key_check"), 0);
  std::printf("[ figures  ] experiment add: %d SIGKILLs, %d completed, %lld whole experiments\n", kills, completed,
              static_cast<long long>(n));
}

}  // namespace
}  // namespace rigtwin::test
