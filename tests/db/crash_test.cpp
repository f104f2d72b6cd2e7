// A process SIGKILLed in the middle of a large transaction must leave the file consistent
// (PRAGMA integrity_check = ok) and holding exactly what was committed (issue 2 "Bad input",
// issue 4 "Recording"). The writer is a real forked child; the file is real.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

std::string integrity(Connection& db) {
  Statement st = db.prepare("PRAGMA integrity_check");
  st.step();
  return st.column_text(0);
}

std::int64_t scalar(Connection& db, const std::string& sql) {
  Statement st = db.prepare(sql);
  st.step();
  return st.column_int64(0);
}

/// Reads one '\n'-terminated line from fd (blocking); empty on EOF.
std::string read_line(int fd) {
  std::string s;
  char c = 0;
  while (::read(fd, &c, 1) == 1) {
    if (c == '\n') return s;
    s += c;
  }
  return s;
}

void say(int fd, const std::string& s) {
  const std::string line = s + "\n";
  if (::write(fd, line.data(), line.size()) < 0) ::_exit(3);
}

std::uintmax_t file_size(const std::string& f) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(f, ec);
  return ec ? 0 : n;
}

}  // namespace

TEST(Crash, KillDuringALargeSampleBatchKeepsExactlyTheCommittedBatches) {
  DbTempDir dir;
  const auto file = dir.file();
  { (void)open_database(file); }
  constexpr std::size_t cBatch = 1000;
  constexpr int cCommitted = 5;
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(pipefd[0]);
    try {
      Connection db = open_database(file);
      SensorRunInfo info;
      info.source_uri = "virtual:";
      info.channels = {"top.x", "top.y", "top.z", "middle.x", "middle.y", "middle.z", "bottom.x", "bottom.y", "bottom.z"};
      // Batches close on row count only (age 1 h), so what is committed is known exactly.
      SensorRunWriter w(db, info, cBatch, 3600.0);
      double v[9] = {};
      std::int64_t tick = 0;
      for (int b = 0; b < cCommitted; ++b)
        for (std::size_t i = 0; i < cBatch; ++i, ++tick) w.append(tick, v);
      say(pipefd[1], std::to_string(w.samples_written()));
      // Now one huge batch: pending rows far beyond the page cache, so SQLite spills them into
      // the WAL before the commit — the kill lands inside this transaction.
      SensorRunWriter big(db, info, std::size_t{1} << 30, 3600.0);
      for (std::int64_t i = 0; i < 3'000'000; ++i) big.append(i, v);
      say(pipefd[1], "flushing");
      big.flush();
      say(pipefd[1], "committed");
      ::pause();
    } catch (...) {
      ::_exit(4);
    }
    ::_exit(0);
  }
  ::close(pipefd[1]);
  const std::string committed = read_line(pipefd[0]);
  ASSERT_EQ(committed, std::to_string(cCommitted * cBatch * 9));
  ASSERT_EQ(read_line(pipefd[0]), "flushing");
  // Wait until the open transaction has spilled > 8 MB into the WAL, then kill it.
  const auto wal = file + "-wal";
  const auto wal0 = file_size(wal);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (file_size(wal) < wal0 + (8u << 20) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the child ended before the kill";
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ::close(pipefd[0]);

  Connection db = open_database(file);
  EXPECT_EQ(integrity(db), "ok");
  const auto runs = list_sensor_runs(db);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].tick_count, cCommitted * cBatch);
  EXPECT_EQ(runs[1].tick_count, 0u);  // the killed batch left nothing
  EXPECT_EQ(load_sensor_run(db, runs[0].run_id).ticks.back(), static_cast<std::int64_t>(cCommitted * cBatch - 1));
  EXPECT_EQ(mark_stale_runs_aborted(db), 2);  // both were left 'running'
}

TEST(Crash, KillDuringExperimentAddsLeavesOnlyWholeExperiments) {
  DbTempDir dir;
  const auto file = dir.file();
  {
    Connection db = open_database(file);
    Powder p;
    p.name = "p";
    p.material_key = "316L";
    p.psd_kind = PsdKind::mono;
    p.psd_diameter_m = 30e-6;
    add_powder(db, p);
    add_container(db, Container{0, "c", 0.05, 0.1, 0.0, ""});
  }
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(pipefd[0]);
    try {
      Connection db = open_database(file);
      ExperimentInput in;
      in.powder = "p";
      in.container = "c";
      in.powder_mass_kg = 0.4;
      in.heights_before_m = std::vector<double>(10, 0.05);
      in.heights_after_m = std::vector<double>(10, 0.045);
      for (int i = 0;; ++i) {
        add_experiment(db, in);
        if (i == 20) say(pipefd[1], "started");
      }
    } catch (...) {
      ::_exit(4);
    }
  }
  ::close(pipefd[1]);
  ASSERT_EQ(read_line(pipefd[0]), "started");
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the child ended before the kill";
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  ::close(pipefd[0]);

  Connection db = open_database(file);
  EXPECT_EQ(integrity(db), "ok");
  const auto n = scalar(db, "SELECT count(*) FROM experiments");
  EXPECT_GT(n, 20);
  // Every experiment is whole: 20 heights and 2 densities each, nothing orphaned.
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM height_readings"), 20 * n);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM experiment_densities"), 2 * n);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM experiments e WHERE (SELECT count(*) FROM height_readings h "
                       "WHERE h.experiment_id = e.id) <> 20"),
            0);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM pragma_foreign_key_check"), 0);
}
