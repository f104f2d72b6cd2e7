// The recorder's two threads in-process (test_record, label unit): the reading thread, the
// writer thread and their bounded queue (app/src/daq_record.cpp) with real virtual sources and a
// real SQLite file — paced, flooding, stopped by a signal, failing on a full "disk". Compiled
// without the DEM core, so scripts/run-sanitizers.sh tsan can run it under ThreadSanitizer cheaply.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <thread>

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
