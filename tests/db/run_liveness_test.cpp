// Liveness of sensor-run recorders (run_liveness.hpp): a run whose recorder lives — in this
// process or another — is never marked aborted; one whose recorder died (however) is, at once.
// Real files, real child processes, real SIGKILL.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

SensorRunInfo one_channel() {
  SensorRunInfo info;
  info.source_uri = "virtual:";
  info.channels = {"top.z"};
  return info;
}

std::string read_pipe_line(int fd) {
  std::string s;
  char c = 0;
  while (::read(fd, &c, 1) == 1 && c != '\n') s += c;
  return s;
}

}  // namespace

TEST(RunLiveness, ALiveWriterOnAnotherConnectionIsLeftAloneAndItsEndIsSeenAtOnce) {
  DbTempDir dir;
  const auto file = dir.file();
  Connection a = open_database(file);
  Connection b = open_database(file);
  std::int64_t run = 0;
  {
    SensorRunWriter w(a, one_channel());
    run = w.run_id();
    const double v[1] = {1e-3};
    w.append(0, v);
    w.flush();
    EXPECT_TRUE(run_has_live_recorder(b.handle(), file, run));
    EXPECT_EQ(running_runs(b, true), std::vector<std::int64_t>{run});
    EXPECT_EQ(mark_stale_runs_aborted(b), 0);
    EXPECT_EQ(load_sensor_run(b, run).status, RunStatus::running);
  }  // destroyed without finish(): the recorder is gone, the run is stale
  EXPECT_FALSE(run_has_live_recorder(b.handle(), file, run));
  EXPECT_EQ(mark_stale_runs_aborted(b), 1);
  EXPECT_EQ(load_sensor_run(b, run).status, RunStatus::aborted);
}

TEST(RunLiveness, AnotherProcessRecordingIsNotAbortedUntilItIsKilled) {
  DbTempDir dir;
  const auto file = dir.file();
  { (void)open_database(file); }
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(pipefd[0]);
    try {
      Connection db = open_database(file);
      SensorRunWriter w(db, one_channel());
      const double v[1] = {2e-3};
      w.append(5, v);
      w.flush();
      const std::string line = std::to_string(w.run_id()) + "\n";
      if (::write(pipefd[1], line.data(), line.size()) < 0) ::_exit(3);
      ::pause();
    } catch (...) {
      ::_exit(4);
    }
    ::_exit(0);
  }
  ::close(pipefd[1]);
  const std::int64_t run = std::stoll(read_pipe_line(pipefd[0]));
  ::close(pipefd[0]);
  Connection db = open_database(file);
  EXPECT_EQ(mark_stale_runs_aborted(db), 0);  // the other recorder is alive
  EXPECT_EQ(load_sensor_run(db, run).status, RunStatus::running);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(mark_stale_runs_aborted(db), 1);  // immediately: no heartbeat timeout to wait for
  EXPECT_EQ(load_sensor_run(db, run).status, RunStatus::aborted);
  const auto events = load_sensor_run_events(db, run);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "aborted");
  EXPECT_EQ(events[0].tick, 5);
  EXPECT_NE(events[0].detail.find("pid " + std::to_string(pid)), std::string::npos) << events[0].detail;
}

TEST(RunLiveness, RunsFromBeforeVersion4AreStaleAndTheMigrationKeepsThem) {
  DbTempDir dir;
  const auto file = dir.file();
  {
    Connection db(file);
    migrate(db, 3);
    db.exec("INSERT INTO sensor_runs (source_uri, channels, tick_resolution_s, status, started_at) "
            "VALUES ('virtual:', 'top.z', 1e-6, 'running', '2026-01-01T00:00:00.000Z')");
  }
  Connection db = open_database(file);
  EXPECT_GE(schema_version(db), 4);
  auto st = db.prepare("SELECT recorder_pid IS NULL, last_commit_at IS NULL FROM sensor_runs WHERE id = 1");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), 1);
  EXPECT_EQ(st.column_int64(1), 1);
  EXPECT_EQ(mark_stale_runs_aborted(db), 1);
}

TEST(RunLiveness, TheWriterRecordsItsPidAndEveryCommit) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  SensorRunWriter w(db, one_channel(), 1);
  const double v[1] = {0.0};
  w.append(1, v);  // batch of 1: committed at once
  auto st = db.prepare("SELECT recorder_pid, recorder_host, last_commit_at FROM sensor_runs WHERE id = ?");
  st.bind(1, w.run_id());
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), ::getpid());
  EXPECT_FALSE(st.column_text(1).empty());
  EXPECT_EQ(st.column_text(2).size(), 24u);  // 2026-12-14T05:08:14.123Z
  w.finish(RunStatus::complete);
  EXPECT_FALSE(run_has_live_recorder(db.handle(), dir.file(), w.run_id()));
}
