// The recorder's two threads in-process (test_record, label unit): the reading thread, the
// writer thread and their bounded queue (app/src/daq_record.cpp) with real virtual sources and a
// real SQLite file — paced, flooding, stopped by a signal, failing on a full "disk". Compiled
// without the DEM core, so scripts/run-sanitizers.sh tsan can run it under ThreadSanitizer cheaply.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "rigtwin/monitor/live_status.hpp"
#include "rigtwin/record/recorder.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

using namespace std::chrono_literals;

std::uint64_t stored(const std::filesystem::path& file) {
  db::Connection c(file.string(), db::OpenMode::read_only);
  std::uint64_t n = 0;
  for (const auto& r : db::list_sensor_runs(c)) n += r.tick_count;
  return n;
}

record::RecordOptions options(const TempDir& dir, const std::string& source) {
  record::RecordOptions o;
  o.source = source;
  o.db = (dir.path / "rig.db").string();
  o.quiet = true;
  return o;
}

TEST(RecordThreads, APacedSourceIsRecordedWhole) {
  TempDir dir;
  auto o = options(dir, "virtual:?table=top&rate_hz=2000&duration_s=0.5&speed=1");
  const auto r = record::record_run(o);
  EXPECT_EQ(r.status, "complete");
  EXPECT_EQ(r.samples, 1000u);
  EXPECT_EQ(stored(o.db), 1000u);
  EXPECT_EQ(r.backpressure_events, 0u);
}

/// What `daq record --serve` hangs on the recorder (app/src/live_monitor.cpp), with the checks.
struct Watcher final : record::RecordObserver {
  monitor::LiveStatus status;
  std::int64_t run_id = 0;
  std::atomic<std::uint64_t> rows{0};
  std::uint64_t last_stored = 0;
  bool stored_ahead_of_read = false, stored_went_back = false;
  std::string finished;
  record::RecordProgress final_progress;
  void on_run_started(std::int64_t id, const std::vector<daq::Channel>& channels, double resolution_s) override {
    run_id = id;
    status.start_run(id, channels, resolution_s);
  }
  void on_samples(const daq::SampleBlock& block, std::size_t n) override {
    rows += n;
    status.add_samples(block, n);
  }
  void on_progress(const record::RecordProgress& p) override {
    stored_ahead_of_read = stored_ahead_of_read || p.samples_stored > p.samples_read;
    stored_went_back = stored_went_back || p.samples_stored < last_stored;
    last_stored = p.samples_stored;
  }
  void on_finished(const std::string& s, const record::RecordProgress& p) override {
    finished = s;
    final_progress = p;
  }
};

// The live monitor's side of a recording (issue 17): the observer sees every recorded row on the
// reading thread while another thread (the server's) reads the status — under TSan here — and
// the committed count it is told never runs ahead of what was read, nor goes back.
TEST(RecordThreads, AnObserverSeesEveryRowWhileAnotherThreadReadsTheStatus) {
  TempDir dir;
  auto o = options(dir, "virtual:?table=top&fx=30&rate_hz=2000&duration_s=1&speed=1");
  Watcher w;
  o.observer = &w;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  std::thread server([&] {
    while (!done.load()) {
      (void)w.status.json();
      ++reads;
      std::this_thread::sleep_for(5ms);
    }
  });
  const auto r = record::record_run(o);
  done.store(true);
  server.join();
  EXPECT_EQ(r.status, "complete");
  EXPECT_EQ(w.rows.load(), r.samples);
  EXPECT_EQ(w.run_id, r.run_id);
  EXPECT_EQ(w.finished, "complete");
  EXPECT_EQ(w.final_progress.samples_stored, 2000U);
  EXPECT_EQ(w.final_progress.samples_read, 2000U);
  EXPECT_FALSE(w.stored_ahead_of_read);
  EXPECT_FALSE(w.stored_went_back);
  EXPECT_GT(reads.load(), 10);
  const nlohmann::json j = w.status.compute();
  ASSERT_EQ(j["channels"].size(), 3U);
  EXPECT_TRUE(j["channels"][0]["ok"].get<bool>()) << j["channels"][0].dump();
}

TEST(RecordThreads, AFloodThroughASmallQueueIsHeldBackAndKeptWhole) {
  TempDir dir;
  auto o = options(dir, "virtual:?table=top&rate_hz=1000000&duration_s=0.2&speed=1");
  o.queue_bytes = 256 << 10;
  const auto r = record::record_run(o);
  EXPECT_EQ(r.samples, 200000u);
  EXPECT_EQ(stored(o.db), 200000u);
  EXPECT_GE(r.backpressure_events, 1u);
  EXPECT_GT(r.read_paused_s, 0.0);
  EXPECT_LE(r.queue_high_water_bytes, 2u * o.queue_bytes);
}

TEST(RecordThreads, ASignalEndsTheRunAbortedWithEverythingReadStored) {
  TempDir dir;
  auto o = options(dir, "virtual:?table=top&rate_hz=5000&duration_s=30&speed=1");
  std::thread stopper([&] {
    // Once samples are committed the recorder's handler is installed: it catches the signal.
    for (int i = 0; i < 500; ++i) {
      std::this_thread::sleep_for(20ms);
      try {
        if (std::filesystem::exists(o.db) && stored(o.db) > 500) break;
      } catch (const std::exception&) {
      }
    }
    ::kill(::getpid(), SIGTERM);
  });
  const auto r = record::record_run(o);
  stopper.join();
  EXPECT_EQ(r.status, "aborted");
  EXPECT_EQ(r.signal, SIGTERM);
  EXPECT_GT(r.samples, 500u);
  EXPECT_EQ(stored(o.db), r.samples);
}

TEST(RecordThreads, AWriteFailureStopsReadingAndSaysHowMuchIsKept) {
  TempDir dir;
  auto o = options(dir, "virtual:?rate_hz=20000&duration_s=60");
  { (void)db::open_database(o.db); }
  // This process's file-size limit is the full disk; SIGXFSZ ignored so write() fails (EFBIG).
  struct rlimit old {};
  ::getrlimit(RLIMIT_FSIZE, &old);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = std::filesystem::file_size(o.db) + (2u << 20);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string what;
  try {
    (void)record::record_run(o);
  } catch (const std::exception& e) {
    what = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_NE(what.find("stopped"), std::string::npos) << what;
  const auto kept = stored(o.db);
  EXPECT_GT(kept, 0u);
  EXPECT_NE(what.find("keeps the " + std::to_string(kept) + " samples"), std::string::npos) << what;
}

}  // namespace
}  // namespace rigtwin::test
