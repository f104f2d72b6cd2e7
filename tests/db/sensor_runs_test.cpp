// SensorRunWriter / load_sensor_run: lossless, batched sample storage (issue 4 "Recording").
#include "rigtwin/db/sensor_runs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

SensorRunInfo three_channels() {
  SensorRunInfo info;
  info.source_uri = "virtual:";
  info.channels = {"top.x", "top.y", "bottom.z"};
  info.tick_resolution_s = 1e-6;
  info.metadata_json = R"({"sample_rate_hz": 5000})";
  return info;
}

std::int64_t stored_ticks(Connection& db, std::int64_t run) {
  Statement st = db.prepare("SELECT count(*) FROM sensor_samples WHERE run_id = ?");
  st.bind(1, run);
  st.step();
  return st.column_int64(0);
}

}  // namespace

TEST(SensorRuns, RoundTripKeepsTicksExactAndNaNAsMissing) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::int64_t big = (std::int64_t{1} << 53) + 1;  // not representable as a double
  std::int64_t run = 0;
  {
    SensorRunWriter w(db, three_channels(), /*batch_rows=*/7, /*max_batch_age_s=*/10.0);
    run = w.run_id();
    for (std::int64_t i = 0; i < 100; ++i) {
      const double v[3] = {1e-3 * static_cast<double>(i), i % 10 == 0 ? nan : -2.5e-6, i == 50 ? inf : -0.0};
      w.append(big + 200 * i, v);
    }
    w.finish(RunStatus::complete);
    EXPECT_EQ(w.samples_written(), 300u);
  }
  const auto data = load_sensor_run(db, run);
  EXPECT_EQ(data.status, RunStatus::complete);
  EXPECT_EQ(data.info.channels, three_channels().channels);
  EXPECT_EQ(data.info.source_uri, "virtual:");
  EXPECT_EQ(data.info.tick_resolution_s, 1e-6);
  EXPECT_EQ(data.info.metadata_json, three_channels().metadata_json);
  ASSERT_EQ(data.ticks.size(), 100u);
  ASSERT_EQ(data.values_m.size(), 300u);
  for (std::size_t i = 0; i < 100; ++i) {
    EXPECT_EQ(data.ticks[i], big + 200 * static_cast<std::int64_t>(i));
    EXPECT_EQ(data.values_m[3 * i], 1e-3 * static_cast<double>(i));  // bit-exact doubles
    if (i % 10 == 0) EXPECT_TRUE(std::isnan(data.values_m[3 * i + 1]));
    else EXPECT_EQ(data.values_m[3 * i + 1], -2.5e-6);
  }
  EXPECT_TRUE(std::isinf(data.values_m[3 * 50 + 2]));
  EXPECT_TRUE(std::signbit(data.values_m[3 * 1 + 2]));  // -0.0 kept
}

TEST(SensorRuns, OutOfOrderAndRepeatedTicksAreKeptAndSortedOnLoad) {
  Connection db = open_database(":memory:");
  SensorRunInfo info = three_channels();
  info.channels = {"middle.z"};
  SensorRunWriter w(db, info, 2, 10.0);
  for (std::int64_t t : {10, 30, 20, 30, 5}) {
    const double v = static_cast<double>(t);
    w.append(t, std::span<const double>(&v, 1));
  }
  w.event(20, "out_of_order", "tick 20 after 30");
  w.finish(RunStatus::complete);
  const auto data = load_sensor_run(db, w.run_id());
  EXPECT_EQ(data.ticks, (std::vector<std::int64_t>{5, 10, 20, 30, 30}));
  EXPECT_EQ(data.values_m, (std::vector<double>{5, 10, 20, 30, 30}));
}

TEST(SensorRuns, QuarantineAndEventsAreStoredAndCounted) {
  Connection db = open_database(":memory:");
  SensorRunWriter w(db, three_channels(), 1000, 10.0);
  w.quarantine(17, "0.001,abc,\xff", "field 2: not a number");
  w.quarantine(18, "", "empty line");
  w.event(1234, "gap", "no data for 0.5 s");
  w.event(2000, "reconnect", "tcp:127.0.0.1:5000 attempt 2");
  EXPECT_EQ(w.quarantined(), 2u);
  w.finish(RunStatus::aborted);
  const auto lines = load_quarantined_lines(db, w.run_id());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].line_number, 17);
  EXPECT_EQ(lines[0].raw, "0.001,abc,\xff");  // raw bytes kept as received
  EXPECT_EQ(lines[1].reason, "empty line");
  const auto events = load_sensor_run_events(db, w.run_id());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, "gap");
  EXPECT_EQ(events[1].tick, 2000);
  const auto runs = list_sensor_runs(db);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, RunStatus::aborted);
  EXPECT_EQ(runs[0].quarantined, 2u);
  EXPECT_EQ(runs[0].events, 2u);
  EXPECT_FALSE(runs[0].ended_at.empty());
  EXPECT_EQ(load_sensor_run(db, w.run_id()).quarantined, 2u);
}

TEST(SensorRuns, BatchIsCommittedWhenFullAndVisibleToAnotherConnection) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  Connection reader(dir.file(), OpenMode::read_only);
  SensorRunWriter w(db, three_channels(), /*batch_rows=*/10, /*max_batch_age_s=*/3600.0);
  const double v[3] = {1, 2, 3};
  for (int i = 0; i < 9; ++i) w.append(i, v);
  EXPECT_EQ(stored_ticks(reader, w.run_id()), 0);
  EXPECT_EQ(w.samples_written(), 0u);
  w.append(9, v);
  EXPECT_EQ(stored_ticks(reader, w.run_id()), 10);
  EXPECT_EQ(w.samples_written(), 30u);
  w.append(10, v);
  w.flush();
  EXPECT_EQ(stored_ticks(reader, w.run_id()), 11);
}

TEST(SensorRuns, BatchIsCommittedWhenOldEnough) {
  Connection db = open_database(":memory:");
  SensorRunWriter w(db, three_channels(), /*batch_rows=*/1 << 20, /*max_batch_age_s=*/0.01);
  const double v[3] = {1, 2, 3};
  w.append(0, v);
  EXPECT_EQ(w.samples_written(), 0u);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  w.append(1, v);  // the batch's first row is now older than 0.01 s
  EXPECT_EQ(w.samples_written(), 6u);
}

TEST(SensorRuns, DestructorFlushesAndLeavesTheRunRunning) {
  Connection db = open_database(":memory:");
  std::int64_t run = 0;
  {
    SensorRunWriter w(db, three_channels(), 1000, 3600.0);
    run = w.run_id();
    const double v[3] = {1, 2, 3};
    w.append(0, v);
  }
  const auto data = load_sensor_run(db, run);
  EXPECT_EQ(data.status, RunStatus::running);
  EXPECT_EQ(data.ticks.size(), 1u);
}

TEST(SensorRuns, StaleRunningRunsAreMarkedAbortedWithAnEvent) {
  Connection db = open_database(":memory:");
  std::int64_t stale = 0, done = 0;
  {
    SensorRunWriter a(db, three_channels());
    stale = a.run_id();
    const double v[3] = {1, 2, 3};
    a.append(77, v);
  }
  {
    SensorRunWriter b(db, three_channels());
    done = b.run_id();
    b.finish(RunStatus::complete);
  }
  EXPECT_EQ(mark_stale_runs_aborted(db), 1);
  EXPECT_EQ(load_sensor_run(db, stale).status, RunStatus::aborted);
  EXPECT_EQ(load_sensor_run(db, done).status, RunStatus::complete);
  const auto events = load_sensor_run_events(db, stale);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "aborted");
  EXPECT_EQ(events[0].tick, 77);
  EXPECT_EQ(mark_stale_runs_aborted(db), 0);
}

TEST(SensorRuns, RejectsBadRunInfo) {
  Connection db = open_database(":memory:");
  auto info = three_channels();
  info.channels = {"top.x", "top.q"};
  EXPECT_THROW(SensorRunWriter(db, info), rigtwin::InputError);
  info.channels = {"top.x", "top.x"};
  EXPECT_THROW(SensorRunWriter(db, info), rigtwin::InputError);
  info.channels = {};
  EXPECT_THROW(SensorRunWriter(db, info), rigtwin::InputError);
  info = three_channels();
  info.tick_resolution_s = 0.0;
  EXPECT_THROW(SensorRunWriter(db, info), rigtwin::InputError);
  info = three_channels();
  info.metadata_json = "{oops";
  EXPECT_THROW(SensorRunWriter(db, info), rigtwin::InputError);
  info = three_channels();
  info.experiment_id = 42;
  try {
    SensorRunWriter w(db, info);
    FAIL() << "no exception";
  } catch (const rigtwin::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("experiment 42 not found"), std::string::npos);
  }
  EXPECT_TRUE(list_sensor_runs(db).empty());
  SensorRunWriter w(db, three_channels());
  const double two[2] = {1, 2};
  EXPECT_THROW(w.append(0, two), std::invalid_argument);
  w.finish(RunStatus::complete);
  const double three[3] = {1, 2, 3};
  EXPECT_THROW(w.append(1, three), std::logic_error);
  EXPECT_THROW((void)load_sensor_run(db, 999), rigtwin::InputError);
}

// What `rigtwin monitor` reads while another connection records (issue 17): only the rows
// committed since its last look, in arrival order, and the run's counters without a scan.
TEST(SensorRuns, AFollowerReadsOnlyWhatIsNewAndTheCountersAsTheyGrow) {
  DbTempDir dir;
  Connection writer_db = open_database(dir.file());
  Connection reader = open_database(dir.file(), OpenMode::read_only);
  EXPECT_FALSE(newest_sensor_run(reader).has_value());
  SensorRunWriter w(writer_db, three_channels(), /*batch_rows=*/10, /*max_batch_age_s=*/10.0);
  EXPECT_EQ(newest_sensor_run(reader), w.run_id());
  SensorRunProgress p = sensor_run_progress(reader, w.run_id());
  EXPECT_EQ(p.last_seq, -1);
  EXPECT_EQ(p.status, RunStatus::running);
  EXPECT_EQ(p.info.channels, three_channels().channels);
  std::int64_t seen = -1;
  std::vector<std::int64_t> ticks;
  for (std::int64_t i = 0; i < 25; ++i) {
    const double v[3] = {static_cast<double>(i), 2.0 * static_cast<double>(i), -1.0};
    w.append(1000 - i, v);  // descending ticks: the follower keeps arrival order
    if (i % 10 == 9) {      // a batch of 10 has committed
      const SensorSampleChunk c = load_sensor_samples_after(reader, w.run_id(), 3, seen, 1000);
      ASSERT_EQ(c.ticks.size(), 10U) << i;
      EXPECT_EQ(c.values_m.size(), 30U);
      EXPECT_EQ(c.values_m[0], static_cast<double>(i - 9));
      EXPECT_EQ(c.values_m[1], 2.0 * static_cast<double>(i - 9));
      seen = c.last_seq;
      ticks.insert(ticks.end(), c.ticks.begin(), c.ticks.end());
    }
  }
  EXPECT_EQ(seen, 19);
  EXPECT_TRUE(load_sensor_samples_after(reader, w.run_id(), 3, seen, 1000).ticks.empty());  // 5 pending, not committed
  w.quarantine(3, "garbage", "not a number");
  w.event(1000, "gap", "12 ms without samples");
  w.event(1001, "reconnect", "back");
  w.finish(RunStatus::complete);
  const SensorSampleChunk rest = load_sensor_samples_after(reader, w.run_id(), 3, seen, 2);  // at most 2 rows
  EXPECT_EQ(rest.ticks.size(), 2U);
  EXPECT_EQ(rest.last_seq, 21);
  p = sensor_run_progress(reader, w.run_id());
  EXPECT_EQ(p.status, RunStatus::complete);
  EXPECT_EQ(p.last_seq, 24);
  EXPECT_EQ(p.quarantined, 1U);
  EXPECT_EQ(p.events, 2U);
  EXPECT_EQ(p.gaps, 1U);
  EXPECT_EQ(p.reconnects, 1U);
  EXPECT_EQ(ticks.front(), 1000);
  EXPECT_EQ(ticks.back(), 981);
  EXPECT_THROW((void)sensor_run_progress(reader, 99), rigtwin::InputError);
  EXPECT_THROW((void)load_sensor_samples_after(reader, w.run_id(), 2, -1, 10), Error);  // wrong width: corrupt
}
