// Fault injection (issue 7): disk full, a read-only database (at start; its file system turning
// read-only mid-run), the database locked by another process (at start and mid-run), the serial
// device unplugged (pty closed), the TCP peer resetting, a sensor flooding faster than the
// database takes it. Each ends in a clear message and nothing already recorded is lost: what the
// file holds is an exact prefix of what was sent.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "http_client.hpp"
#include "loop_fs.hpp"
#include "record_test_util.hpp"
#include "rigtwin/db/schema.hpp"

namespace rigtwin::test {
namespace {

using namespace std::chrono_literals;

// N of the recorder's "... keeps the N samples ..." message, if it says so. (Not std::regex: GCC
// 12 with -fsanitize=address -O2 warns maybe-uninitialized inside <regex>, an error under -Werror.)
std::optional<std::uint64_t> kept_samples_in(const std::string& inText) {
  const std::string key = "keeps the ";
  for (auto at = inText.find(key); at != std::string::npos; at = inText.find(key, at + 1)) {
    std::size_t end = at + key.size();
    while (end < inText.size() && inText[end] >= '0' && inText[end] <= '9') ++end;
    if (end == at + key.size() || inText.compare(end, 8, " samples") != 0) continue;
    return std::stoull(inText.substr(at + key.size(), end - at - key.size()));
  }
  return std::nullopt;
}

using nlohmann::json;

bool has_event(const std::filesystem::path& dbfile, std::int64_t run, const std::string& kind, const std::string& text) {
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  for (const auto& e : db::load_sensor_run_events(conn, run)) {
    if (e.kind == kind && e.detail.find(text) != std::string::npos) return true;
  }
  return false;
}

/// Waits until run `run` (or the last run) holds at least `ticks` rows.
bool wait_for_rows(const std::filesystem::path& dbfile, std::uint64_t ticks, std::chrono::milliseconds limit = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    try {
      const auto runs = runs_of(dbfile);
      if (!runs.empty() && runs.back().tick_count >= ticks) return true;
    } catch (const std::exception&) {
    }
  }
  return false;
}

/// A process holding the database's write lock (BEGIN IMMEDIATE) until `hold` has passed.
pid_t hold_write_lock(const std::filesystem::path& dbfile, std::chrono::milliseconds hold) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipefd[0]);
    try {
      db::Connection conn(dbfile.string());
      conn.exec("BEGIN IMMEDIATE");
      if (::write(pipefd[1], "L", 1) != 1) ::_exit(3);
      std::this_thread::sleep_for(hold);
      conn.exec("COMMIT");
    } catch (...) {
      ::_exit(4);
    }
    ::_exit(0);
  }
  ::close(pipefd[1]);
  char c = 0;
  const bool locked = ::read(pipefd[0], &c, 1) == 1;
  ::close(pipefd[0]);
  return locked ? pid : -1;
}

std::string rows_text(int from, int to) {
  std::string s;
  for (int i = from; i < to; ++i) s += fmt::format("{:.6f},{:.4f},{:.4f}\n", i * 0.001, std::sin(0.1 * i), -0.01 * i);
  return s;
}

TEST(Faults, DiskFullStopsWithAClearMessageAndKeepsEveryCommittedSample) {
  TempDir dir;
  const auto log = generate_log(dir.path / "run.csv", 30.0);
  const auto dbfile = dir.path / "rig.db";
  { (void)db::open_database(dbfile.string()); }
  const auto limit = static_cast<rlim_t>(std::filesystem::file_size(dbfile) + (3u << 20));
  const auto err = dir.path / "err.txt";
  const auto out = dir.path / "out.txt";
  // The "disk" is the file-size limit of the recorder's process: every file it writes (the
  // database, its WAL) stops growing at `limit`. SIGXFSZ ignored, so write() fails with EFBIG
  // as it would with ENOSPC on a full disk. Needs no root (a tmpfs mount would).
  const pid_t child = spawn_rigtwin(
      {"daq", "record", "--source", "replay:" + log.file.string(), "--db", dbfile.string(), "--quiet"},
      [limit] {
        ::signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl {limit, limit};
        ::setrlimit(RLIMIT_FSIZE, &rl);
      },
      out.string(), err.string());
  const int rc = wait_exit(child);
  const std::string text = slurp_file(err);
  EXPECT_EQ(rc, 1) << text;
  EXPECT_NE(text.find("stopped"), std::string::npos) << text;
  EXPECT_TRUE(text.find("disk") != std::string::npos || text.find("File too large") != std::string::npos) << text;
  ASSERT_EQ(integrity_of(dbfile), "ok");
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_GT(runs[0].tick_count, 1000u);
  EXPECT_LT(runs[0].tick_count, log.rows());
  // The message states exactly what the file keeps.
  const auto kept = kept_samples_in(text);
  ASSERT_TRUE(kept.has_value()) << text;
  EXPECT_EQ(*kept, runs[0].tick_count);
  EXPECT_EQ(expect_prefix_of(dbfile, runs[0].run_id, log), runs[0].tick_count);
  // With room again, the next recorder closes the run (aborted unless the failed one could) and records.
  const auto next = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.1", "--db",
                             dbfile.string(), "--json", "--quiet"});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_EQ(runs_of(dbfile)[0].status, db::RunStatus::aborted);
  std::printf("[ figures  ] disk full at %llu bytes: %llu of %zu samples committed and kept\n",
              static_cast<unsigned long long>(limit), static_cast<unsigned long long>(runs[0].tick_count), log.rows());
}

TEST(Faults, AReadOnlyDatabaseIsRefusedAndLeftUntouched) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  ASSERT_EQ(run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.2", "--db", dbfile.string(),
                     "--quiet"}).exit_code, 0);
  ::chmod(dbfile.c_str(), 0444);
  const auto before = slurp_file(dbfile);
  const auto r = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.2", "--db",
                          dbfile.string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  EXPECT_EQ(slurp_file(dbfile), before);
  ::chmod(dbfile.c_str(), 0644);
  EXPECT_EQ(runs_of(dbfile).size(), 1u);
  EXPECT_EQ(integrity_of(dbfile), "ok");
}

TEST(Faults, AFileSystemTurnedReadOnlyMidRunStopsWithAClearMessageAndKeepsEveryCommittedBatch) {
  TempDir dir;
  LoopExt4 fs(dir.path);
  if (!fs.unavailable().empty()) GTEST_SKIP() << fs.unavailable();
  const auto log = generate_log(dir.path / "run.csv", 10.0);
  const auto dbfile = fs.path() / "rig.db";
  const auto err = dir.path / "err.txt";
  // Five times real time (about 2 s for the whole log): committing a batch every 0.2 s or so.
  const pid_t rec = spawn_rigtwin({"daq", "record", "--source", "replay:" + log.file.string() + "?speed=5", "--db",
                                   dbfile.string(), "--quiet"}, {}, "/dev/null", err.string());
  ASSERT_TRUE(wait_for_rows(dbfile, 5000));
  ASSERT_TRUE(fs.turn_read_only());
  const int rc = wait_exit(rec);
  const std::string text = slurp_file(err);
  EXPECT_EQ(rc, 1) << text;
  EXPECT_NE(text.find("recording into " + dbfile.string() + " stopped"), std::string::npos) << text;
  EXPECT_NE(text.find("disk I/O error"), std::string::npos) << text;
  EXPECT_NE(text.find("read-only"), std::string::npos) << text;
  const auto kept_opt = kept_samples_in(text);
  ASSERT_TRUE(kept_opt.has_value()) << text;
  const std::uint64_t kept = *kept_opt;
  // Writable again (repaired, mounted anew): every batch the recorder called committed is there.
  ASSERT_TRUE(fs.remount_writable());
  ASSERT_EQ(integrity_of(dbfile), "ok");
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].tick_count, kept) << text;
  EXPECT_GE(kept, 5000u);
  EXPECT_LT(kept, log.rows());
  EXPECT_EQ(expect_prefix_of(dbfile, runs[0].run_id, log), kept);
  // The failed recorder could not close its run; the next one marks it aborted and records.
  const auto next = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.1", "--db",
                             dbfile.string(), "--quiet"});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_EQ(runs_of(dbfile)[0].status, db::RunStatus::aborted);
  EXPECT_EQ(integrity_of(dbfile), "ok");
  std::printf("[ figures  ] file system read-only mid-run: %llu of %zu samples committed and kept\n",
              static_cast<unsigned long long>(kept), log.rows());
}

TEST(Faults, ADatabaseOnAReadOnlyFileSystemIsRefusedAtStartNamingTheFile) {
  TempDir dir;
  LoopExt4 fs(dir.path);
  if (!fs.unavailable().empty()) GTEST_SKIP() << fs.unavailable();
  const auto dbfile = fs.path() / "rig.db";
  ASSERT_EQ(run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.2", "--db", dbfile.string(),
                     "--quiet"}).exit_code, 0);
  ASSERT_TRUE(fs.turn_read_only());
  const auto r = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.2", "--db",
                          dbfile.string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(dbfile.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("database file is"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("read-only file system"), std::string::npos) << r.err;
  ASSERT_TRUE(fs.remount_writable());
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, db::RunStatus::complete);
  EXPECT_EQ(integrity_of(dbfile), "ok");
}

TEST(Faults, ALockedDatabaseIsWaitedForThenRefusedWithAClearMessage) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  { (void)db::open_database(dbfile.string()); }
  // Held longer than the recorder waits: refused, quickly, saying why.
  const pid_t holder = hold_write_lock(dbfile, 4000ms);
  ASSERT_GT(holder, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.2", "--db",
                          dbfile.string(), "--lock-timeout-s", "0.3", "--quiet"});
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("locked by another connection or process"), std::string::npos) << r.err;
  EXPECT_LT(took_s, 3.0);
  EXPECT_GE(took_s, 0.3);
  ::kill(holder, SIGKILL);
  wait_exit(holder);
  EXPECT_EQ(runs_of(dbfile).size(), 0u);
  // Held for a second, within the default 5 s: the recorder waits and records everything.
  const pid_t brief = hold_write_lock(dbfile, 1000ms);
  ASSERT_GT(brief, 0);
  const auto ok = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&rate_hz=1000&duration_s=0.5", "--db",
                           dbfile.string(), "--json", "--quiet"});
  EXPECT_EQ(wait_exit(brief), 0);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(json::parse(ok.out)["samples"], 500);
  EXPECT_EQ(runs_of(dbfile).at(0).tick_count, 500u);
}

TEST(Faults, ADatabaseLockedMidRunIsWaitedOutWithoutLosingASample) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto err = dir.path / "err.txt";
  const auto out = dir.path / "out.txt";
  const pid_t rec = spawn_rigtwin({"daq", "record", "--source", "virtual:?table=top&rate_hz=2000&duration_s=3&speed=1",
                                   "--db", dbfile.string(), "--lock-timeout-s", "0.2", "--json", "--quiet"},
                                  {}, out.string(), err.string());
  ASSERT_TRUE(wait_for_rows(dbfile, 400));
  // Locked 1.5 s: many busy timeouts of the recorder's 0.2 s; it must hold the samples meanwhile.
  const pid_t holder = hold_write_lock(dbfile, 1500ms);
  ASSERT_GT(holder, 0);
  EXPECT_EQ(wait_exit(holder), 0);
  ASSERT_EQ(wait_exit(rec), 0) << slurp_file(err);
  const auto j = json::parse(slurp_file(out));
  EXPECT_EQ(j["samples"], 6000);
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].tick_count, 6000u);
  EXPECT_EQ(runs[0].status, db::RunStatus::complete);
  EXPECT_TRUE(has_event(dbfile, runs[0].run_id, "backpressure", "database locked by another process"));
  EXPECT_NE(slurp_file(err).find("still waiting"), std::string::npos) << slurp_file(err);
}

/// After the device or peer is gone: the recorder keeps trying, says so on stderr (`warning`),
/// records a reconnect event (`event_text`), and SIGTERM ends the run aborted holding exactly the
/// `rows` sent.
void expect_lost_then_stopped(pid_t rec, const std::filesystem::path& dbfile, const std::filesystem::path& err,
                              const std::string& warning, std::uint64_t rows, const std::string& event_text) {
  std::this_thread::sleep_for(500ms);
  ::kill(rec, SIGTERM);
  EXPECT_EQ(wait_exit(rec), 128 + SIGTERM);
  const std::string log = slurp_file(err);
  EXPECT_NE(log.find(warning), std::string::npos) << log;
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].tick_count, rows) << log;
  EXPECT_EQ(runs[0].status, db::RunStatus::aborted);
  EXPECT_TRUE(has_event(dbfile, runs[0].run_id, "reconnect", event_text));
}

/// /proc/<pid>/fd has an entry pointing at `path`.
bool has_open(pid_t pid, const std::string& path) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code ec2;
    if (std::filesystem::read_symlink(e.path(), ec2).string() == path) return true;
  }
  return false;
}

TEST(Faults, SerialDeviceUnpluggedMidRunKeepsEverySampleAndSaysSo) {
  // O_CLOEXEC: the recorder started below must not inherit the master, or closing it here would
  // not unplug anything.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) GTEST_SKIP() << "no pseudo-terminals here";
  const std::string slave = ::ptsname(master);
  TempDir dir;
  // The recorder opens a link to the pty, as udev names a USB adapter; unplugging removes both,
  // so its reopen attempts cannot land on a pty number reused by another test.
  const auto device = dir.path / "ttyRIG0";
  std::filesystem::create_symlink(slave, device);
  const auto dbfile = dir.path / "rig.db";
  const auto err = dir.path / "err.txt";
  const pid_t rec = spawn_rigtwin({"daq", "record", "--source",
                                   "serial:" + device.string() + "?reopen_ms=50&reopen_max_ms=200", "--db",
                                   dbfile.string()}, {}, "/dev/null", err.string());
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!has_open(rec, slave) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(has_open(rec, slave)) << "the recorder never opened " << slave;
  const std::string text = "time_s,top.z_mm,middle.z_mm\n" + rows_text(0, 200);
  ASSERT_EQ(::write(master, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ASSERT_TRUE(wait_for_rows(dbfile, 200));
  ::close(master);  // unplugged: the slave side reads EIO, the device node goes away
  std::filesystem::remove(device);
  expect_lost_then_stopped(rec, dbfile, err, "connection lost", 200, "device vanished");
}

TEST(Faults, TcpPeerResetMidRunKeepsEverySampleAndSaysSo) {
  LoopbackListener listener;  // close-on-exec: not inherited by the recorder
  ASSERT_GT(listener.port(), 0);
  const int port = listener.port();
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto err = dir.path / "err.txt";
  const pid_t rec = spawn_rigtwin({"daq", "record", "--source",
                                   fmt::format("tcp:127.0.0.1:{}?backoff_ms=50&backoff_max_ms=200", port), "--db",
                                   dbfile.string()}, {}, "/dev/null", err.string());
  pollfd pfd{listener.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&pfd, 1, 5000), 1) << "the recorder never connected";
  const int peer = ::accept(listener.fd(), nullptr, nullptr);
  ASSERT_GE(peer, 0);
  listener.close();  // no second chance: reconnects are refused from now on
  const std::string text = "time_s,top.z_mm,middle.z_mm\n" + rows_text(0, 300);
  ASSERT_EQ(::send(peer, text.data(), text.size(), 0), static_cast<ssize_t>(text.size()));
  ASSERT_TRUE(wait_for_rows(dbfile, 300));
  linger lg{1, 0};  // close with RST, not FIN
  ::setsockopt(peer, SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
  ::close(peer);
  expect_lost_then_stopped(rec, dbfile, err, "connection lost (Connection reset by peer)", 300, "reset");
}

TEST(Faults, ASensorFloodingFasterThanTheDatabaseIsHeldBackAndReportedNeverDropped) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto err = dir.path / "err.txt";
  const auto out = dir.path / "out.txt";
  // 1 MHz in real time on three channels through a 1 MiB queue: about what SQLite takes on this
  // machine when idle (the queue's high water was 0.96 MiB of 1 without a stall), so to make the
  // database the slower side on any machine another process also holds its write lock for
  // 300 ms mid-run, as a reader's long transaction would.
  const pid_t rec = spawn_rigtwin({"daq", "record", "--source", "virtual:?table=top&rate_hz=1000000&duration_s=1&speed=1",
                                   "--db", dbfile.string(), "--queue-mb", "1", "--json"},
                                  {}, out.string(), err.string());
  ASSERT_TRUE(wait_for_rows(dbfile, 50000));
  const pid_t holder = hold_write_lock(dbfile, 300ms);
  ASSERT_GT(holder, 0);
  EXPECT_EQ(wait_exit(holder), 0);
  ASSERT_EQ(wait_exit(rec), 0) << slurp_file(err);
  const auto j = json::parse(slurp_file(out));
  EXPECT_EQ(j["samples"], 1000000);
  EXPECT_GE(j["backpressure_events"].get<int>(), 1);
  EXPECT_GT(j["read_paused_s"].get<double>(), 0.0);
  EXPECT_LE(j["queue_high_water_bytes"].get<double>(), 2.0 * (1 << 20));  // bounded (+ one batch)
  const auto runs = runs_of(dbfile);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].tick_count, 1000000u);  // every sample, none dropped
  EXPECT_TRUE(has_event(dbfile, runs[0].run_id, "backpressure", "write queue full"));
  EXPECT_NE(slurp_file(err).find("backpressure"), std::string::npos);
  std::printf("[ figures  ] flood: 1000000 samples at 1 MHz, %d backpressure events, reading paused %.2f s, all kept\n",
              j["backpressure_events"].get<int>(), j["read_paused_s"].get<double>());
}

}  // namespace
}  // namespace rigtwin::test
