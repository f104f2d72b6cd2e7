// `rigtwin daq record`: every sample of a source into the project's SQLite file (issue 4
// "Recording", issue 7 "Reliability"). Batching, WAL and the status column are
// db::SensorRunWriter's; this loop adds the run's life cycle: stale runs (no live recorder) marked
// aborted at start, the run created once the channels are known (after the header of a CSV
// stream), bad lines and events kept, a signal ending the run as aborted after the last batch is
// flushed. Reading and writing run on two threads joined by a bounded queue, so a slow or locked
// database holds the reader back visibly (backpressure events) instead of losing samples.
#include "rigtwin/record/recorder.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <exception>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sqlite3.h>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/daq/batch_queue.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::record {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Lock-free, so safe to set from a signal handler and to read from both threads.
std::atomic<int> gStopSignal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) { gStopSignal.store(sig); }

/// SIGINT/SIGTERM set a flag the loop polls (at least every 100 ms); restored on scope exit.
class StopSignals {
 public:
  StopSignals() {
    gStopSignal.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &mOldInt);
    sigaction(SIGTERM, &sa, &mOldTerm);
  }
  ~StopSignals() {
    sigaction(SIGINT, &mOldInt, nullptr);
    sigaction(SIGTERM, &mOldTerm, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction mOldInt {};
  struct sigaction mOldTerm {};
};

std::string metadata_json(const daq::LogMetadata& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : m.entries) j[k] = v;
  return j.dump();
}

bool is_busy(const db::Error& e) { return e.primary_code() == SQLITE_BUSY || e.primary_code() == SQLITE_LOCKED; }

/// The database side of a recording: pops batches and writes them (and the --log-out copy) on
/// its own thread. Owns the SensorRunWriter from start() to join(); nobody else touches it then.
class WriterThread {
 public:
  WriterThread(db::SensorRunWriter& inWriter, daq::LogWriter* inLog, daq::BatchQueue& inQueue)
      : mWriter(inWriter), mLog(inLog), mQueue(inQueue) {}
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;
  ~WriterThread() { join(); }

  void start() { mThread = std::thread([this] { run(); }); }
  void join() {
    if (mThread.joinable()) mThread.join();
  }
  /// After join(): the failure that stopped writing, if any.
  [[nodiscard]] std::exception_ptr error() const { return mError; }
  [[nodiscard]] bool failed() const noexcept { return mFailed.load(); }
  /// Channel values committed so far (any thread).
  [[nodiscard]] std::uint64_t committed_values() const noexcept { return mCommitted.load(std::memory_order_relaxed); }

 private:
  void run() {
    try {
      for (;;) {
        auto batch = mQueue.pop(100ms);
        if (!batch) {
          if (mQueue.drained()) break;
          // A source gone quiet must not leave the last rows uncommitted (kill -9 would lose them).
          guarded([&] { mWriter.flush(); });
          mCommitted.store(mWriter.samples_written(), std::memory_order_relaxed);
          continue;
        }
        write(*batch);
        mCommitted.store(mWriter.samples_written(), std::memory_order_relaxed);
      }
      guarded([&] { mWriter.flush(); });
      mCommitted.store(mWriter.samples_written(), std::memory_order_relaxed);
    } catch (...) {
      mError = std::current_exception();
      mFailed.store(true);
      mQueue.fail();  // the reader stops at its next push
    }
  }

  void write(const daq::ReadBatch& b) {
    const std::size_t w = b.samples.width();
    for (std::size_t r = 0; r < b.samples.rows(); ++r) {
      const double* row = b.samples.values_m.data() + r * w;
      guarded([&] { mWriter.append(b.samples.ticks[r], std::span<const double>(row, w)); });
      if (mLog) mLog->write_row(b.samples.ticks[r], row);
    }
    for (const auto& e : b.errors) guarded([&] { mWriter.quarantine(e.line_number, e.raw, e.reason); });
    for (const auto& e : b.events) guarded([&] { mWriter.event(e.tick, daq::to_string(e.kind), e.detail); });
    if (!b.samples.ticks.empty()) mLastTick = b.samples.ticks.back();
  }

  /// Runs `op` (which may commit a batch). Another process holding the write lock longer than
  /// the busy timeout is waited out: the item `op` added is already pending in the writer, so
  /// only the commit is retried, and the queue absorbs the stall. Anything else is fatal.
  template <class Op>
  void guarded(Op&& op) {
    try {
      op();
    } catch (const db::Error& e) {
      if (!is_busy(e)) throw;
      wait_out_busy(e);
    }
  }

  void wait_out_busy(const db::Error& first) {
    const auto since = Clock::now();
    spdlog::warn("{}; the samples wait in memory and the commit is retried", first.what());
    for (int attempt = 1;; ++attempt) {
      try {
        mWriter.flush();
        break;
      } catch (const db::Error& e) {
        if (!is_busy(e)) throw;
        if (gStopSignal.load() != 0) throw;  // stopping: do not wait for ever
        spdlog::warn("database still locked after {:.1f} s (attempt {}); still waiting",
                     std::chrono::duration<double>(Clock::now() - since).count(), attempt);
      }
    }
    const double waited_s = std::chrono::duration<double>(Clock::now() - since).count();
    spdlog::warn("database free again after {:.1f} s; recording goes on", waited_s);
    mWriter.event(mLastTick, daq::to_string(daq::EventKind::backpressure),
                  fmt::format("database locked by another process for {:.1f} s; samples were held in memory "
                              "and written afterwards (nothing dropped)",
                              waited_s));
  }

  db::SensorRunWriter& mWriter;
  daq::LogWriter* mLog;
  daq::BatchQueue& mQueue;
  std::thread mThread;
  std::exception_ptr mError;
  std::atomic<bool> mFailed{false};
  std::atomic<std::uint64_t> mCommitted{0};
  std::int64_t mLastTick = 0;
};

/// Turns queue waits into warnings and `backpressure` events, at most one a second.
class BackpressureReporter {
 public:
  explicit BackpressureReporter(std::size_t inCapacity) : mCapacity(inCapacity) {}

  /// After each push: may append an event to `outEvents` (written with the next batch).
  void note(const daq::BatchQueue::PushResult& inPush, std::int64_t inTick, std::vector<daq::StreamEvent>& outEvents) {
    const double waited_s = std::chrono::duration<double>(inPush.waited).count();
    mPausedTotal_s += waited_s;
    mPausedSinceReport_s += waited_s;
    const auto now = Clock::now();
    if (waited_s > 0.005 && !mInEpisode && now - mLastReport >= 1s) {
      mInEpisode = true;
      report(inTick, outEvents, now);
    } else if (mInEpisode && now - mLastReport >= 1s) {
      if (mPausedSinceReport_s > 0.005) {
        report(inTick, outEvents, now);
      } else if (inPush.bytes_after < mCapacity / 4) {
        mInEpisode = false;
        spdlog::info("write queue drained below 25 %: the database keeps up again");
      }
    }
  }
  [[nodiscard]] std::uint64_t events() const noexcept { return mEvents; }
  [[nodiscard]] double paused_s() const noexcept { return mPausedTotal_s; }

 private:
  void report(std::int64_t inTick, std::vector<daq::StreamEvent>& outEvents, Clock::time_point inNow) {
    const std::string detail = fmt::format(
        "write queue full ({:.1f} MiB): the database is slower than the source; reading paused {:.2f} s "
        "(total {:.2f} s). Nothing is dropped; a live sensor is held back by flow control or may overrun "
        "its own buffer (then seen as gaps)",
        static_cast<double>(mCapacity) / (1 << 20), mPausedSinceReport_s, mPausedTotal_s);
    spdlog::warn("backpressure: {}", detail);
    outEvents.push_back({inTick, daq::EventKind::backpressure, detail});
    ++mEvents;
    mPausedSinceReport_s = 0.0;
    mLastReport = inNow;
  }

  std::size_t mCapacity;
  bool mInEpisode = false;
  double mPausedTotal_s = 0.0;
  double mPausedSinceReport_s = 0.0;
  Clock::time_point mLastReport{};
  std::uint64_t mEvents = 0;
};

/// Values already calibrated (a log exported from a run recorded with sensor records) must not
/// be calibrated twice.
void refuse_calibrated_source(const daq::LogMetadata& meta) {
  if (meta.get(kSensorCalibrationKey)) {
    throw InputError("sensor_calibration",
                     fmt::format("the source's metadata has '{}' already: its values were calibrated when first "
                                 "recorded; record it without sensor records, unchanged",
                                 kSensorCalibrationKey));
  }
}

/// A sensor record resolved to its column of the run.
struct AppliedCalibration {
  std::size_t column = 0;
  double gain = 1.0;
  double offset_m = 0.0;
};

/// The records that name a channel of the source, and the metadata that stores them with the run.
std::vector<AppliedCalibration> resolve_calibrations(const std::vector<ChannelCalibration>& records,
                                                     const std::vector<daq::Channel>& channels, daq::LogMetadata& meta) {
  std::vector<AppliedCalibration> applied;
  if (records.empty()) return applied;
  refuse_calibrated_source(meta);
  nlohmann::json stored = nlohmann::json::array();
  std::string named, present;
  for (const auto& c : channels) present += (present.empty() ? "" : ",") + c.name();
  for (const auto& r : records) {
    named += (named.empty() ? "" : ",") + r.channel;
    for (std::size_t i = 0; i < channels.size(); ++i) {
      if (channels[i].name() != r.channel) continue;
      applied.push_back({i, r.gain, r.offset_m});
      stored.push_back(nlohmann::json::parse(r.record_json));
    }
  }
  if (applied.empty()) {
    throw InputError("sensor_calibration", fmt::format("no sensor record names a channel of the source (records: {}; "
                                                       "source channels: {})", named, present));
  }
  std::string raw;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (std::none_of(applied.begin(), applied.end(), [i](const AppliedCalibration& a) { return a.column == i; }))
      raw += (raw.empty() ? "" : ",") + channels[i].name();
  }
  if (!raw.empty()) spdlog::warn("no sensor record for {}: recorded as the source gives them", raw);
  meta.set(kSensorCalibrationKey, stored.dump());
  return applied;
}

}  // namespace

RecordResult record_run(const RecordOptions& opt) {
  RecordResult result;
  auto source = daq::open_source(opt.source);  // a bad URI or replay header fails before the
  source->start();                             // file is touched
  if (!opt.calibrations.empty()) refuse_calibrated_source(source->metadata());
  std::optional<db::Connection> conn;
  conn.emplace(db::open_database(opt.db, db::OpenMode::read_write_create, opt.busy_timeout_ms));
  for (const std::int64_t id : db::running_runs(*conn, true)) {
    spdlog::info("run {} is being recorded by another live recorder; left alone", id);
  }
  result.stale_runs_aborted = db::mark_stale_runs_aborted(*conn);
  if (result.stale_runs_aborted > 0) {
    spdlog::warn("marked {} run(s) left 'running' by a killed recorder as aborted", result.stale_runs_aborted);
  }

  StopSignals signals;
  daq::BatchQueue queue(opt.queue_bytes);
  BackpressureReporter backpressure(queue.capacity_bytes());
  std::unique_ptr<db::SensorRunWriter> writer;
  std::unique_ptr<WriterThread> writer_thread;
  std::ofstream log_file;
  std::unique_ptr<daq::LogWriter> log_writer;
  std::vector<daq::LineError> early_errors;  // before the run exists (a CSV stream's header)
  std::vector<daq::StreamEvent> early_events;
  std::vector<daq::StreamEvent> own_events;  // back-pressure, sent with the next batch
  std::optional<std::int64_t> first_tick;
  std::int64_t last_tick = 0;
  double resolution_s = source->tick_resolution_s();
  const auto wall_start = Clock::now();
  auto last_progress = wall_start;
  std::uint64_t progress_samples = 0;
  bool done = false;
  std::string status = "complete";
  record::RecordObserver* const observer = opt.observer;
  std::size_t run_width = 1;  // channels of the run, once it exists
  auto progress = [&] {
    RecordProgress p;
    p.run_id = result.run_id;
    p.samples_read = result.samples;
    p.samples_stored = writer_thread ? writer_thread->committed_values() / run_width : 0;
    p.bad_lines = result.bad_lines;
    p.events = result.events;
    p.gaps = result.gaps;
    p.reconnects = result.reconnects;
    p.backpressure_events = backpressure.events();
    p.read_paused_s = backpressure.paused_s();
    p.queue_bytes = queue.bytes();
    return p;
  };

  std::vector<AppliedCalibration> calibrations;  // resolved on the run's channels
  auto create_run = [&](const std::vector<daq::Channel>& channels, double resolution) {
    daq::LogMetadata meta = source->metadata();
    calibrations = resolve_calibrations(opt.calibrations, channels, meta);
    db::SensorRunInfo info;
    info.source_uri = opt.source;
    info.experiment_id = opt.experiment_id;
    for (const auto& c : channels) info.channels.push_back(c.name());
    info.tick_resolution_s = resolution;
    info.metadata_json = metadata_json(meta);
    writer = std::make_unique<db::SensorRunWriter>(*conn, info);
    run_width = std::max<std::size_t>(1, channels.size());
    result.run_id = writer->run_id();
    spdlog::info("recording {} into {} as run {} ({} channels)", opt.source, opt.db, result.run_id, channels.size());
    if (!opt.log_out.empty()) {
      log_file.open(opt.log_out, std::ios::binary | std::ios::trunc);
      if (!log_file) throw InputError(opt.log_out, "cannot write the CSV copy of the samples here");
      log_writer = std::make_unique<daq::LogWriter>(log_file, channels, resolution);
      log_writer->write_metadata(meta);
      log_writer->write_header();
    }
    for (const auto& e : early_errors) writer->quarantine(e.line_number, e.raw, e.reason);
    for (const auto& e : early_events) writer->event(e.tick, daq::to_string(e.kind), e.detail);
    early_errors.clear();
    early_events.clear();
    writer_thread = std::make_unique<WriterThread>(*writer, log_writer.get(), queue);
    writer_thread->start();
    if (observer) observer->on_run_started(result.run_id, channels, resolution);
  };
  // Ends the writer thread after it has written everything queued; rethrows nothing.
  auto drain_writer = [&] {
    queue.close();
    if (writer_thread) writer_thread->join();
  };

  try {
    while (!done) {
      if (gStopSignal.load() != 0) {
        status = "aborted";
        result.signal = gStopSignal.load();
        spdlog::warn("signal {}: stopping, run ends as aborted", result.signal);
        break;
      }
      if (writer_thread && writer_thread->failed()) break;
      daq::ReadBatch batch = source->read(std::chrono::milliseconds(100));
      if (!writer && batch.samples.rows() > 0) {
        resolution_s = batch.samples.tick_resolution_s;
        create_run(batch.samples.channels, resolution_s);
      }
      std::size_t rows = batch.samples.rows();
      if (rows > 0 && !first_tick) first_tick = batch.samples.ticks.front();
      if (opt.duration_s && first_tick && rows > 0) {  // keep only rows inside the duration
        const auto end_tick = *first_tick + static_cast<std::int64_t>(std::llround(*opt.duration_s / resolution_s));
        while (rows > 0 && batch.samples.ticks[rows - 1] >= end_tick) --rows;
        if (rows < batch.samples.rows()) {
          done = true;
          batch.samples.ticks.resize(rows);
          batch.samples.values_m.resize(rows * batch.samples.width());
        }
      }
      if (rows > 0) last_tick = batch.samples.ticks[rows - 1];
      // Sensor records before anyone sees the values: the monitor, the database and the CSV copy
      // all hold calibrated values (NaN, a missing value, stays NaN).
      for (const AppliedCalibration& c : calibrations) {
        const std::size_t w = batch.samples.width();
        for (std::size_t r = 0; r < rows; ++r) {
          double& v = batch.samples.values_m[r * w + c.column];
          v = c.gain * v + c.offset_m;
        }
      }
      result.samples += rows;
      result.values += rows * batch.samples.width();
      result.bad_lines += batch.errors.size();
      result.events += batch.events.size();
      for (const auto& e : batch.events) {
        if (e.kind == daq::EventKind::gap || e.kind == daq::EventKind::dropout) ++result.gaps;
        if (e.kind == daq::EventKind::reconnect) ++result.reconnects;
      }
      if (observer && writer && rows > 0) observer->on_samples(batch.samples, rows);
      if (batch.finished) done = true;
      if (writer) {
        batch.events.insert(batch.events.end(), own_events.begin(), own_events.end());
        own_events.clear();
        if (!batch.empty()) {
          const auto pushed = queue.push(std::move(batch));
          if (!pushed.accepted) break;  // the writer failed; reported below
          backpressure.note(pushed, last_tick, own_events);
        }
      } else {
        early_errors.insert(early_errors.end(), batch.errors.begin(), batch.errors.end());
        early_events.insert(early_events.end(), batch.events.begin(), batch.events.end());
      }
      if (observer) observer->on_progress(progress());
      const auto now = Clock::now();
      if (opt.duration_s && std::chrono::duration<double>(now - wall_start).count() >= *opt.duration_s + 1.0) {
        done = true;  // a silent live source: stop on the wall clock, one second of grace
      }
      if (!opt.quiet && now - last_progress >= std::chrono::seconds(1)) {
        const double dt = std::chrono::duration<double>(now - last_progress).count();
        spdlog::info("{} samples ({:.0f}/s), {} bad lines, {} events, write queue {:.1f} MiB", result.samples,
                     static_cast<double>(result.samples - progress_samples) / dt, result.bad_lines, result.events,
                     static_cast<double>(queue.bytes()) / (1 << 20));
        last_progress = now;
        progress_samples = result.samples;
      }
    }
  } catch (...) {
    // A header that changes mid-stream: keep what was recorded, mark it aborted.
    drain_writer();
    if (writer) {
      try {
        writer->finish(db::RunStatus::aborted);
      } catch (const std::exception& e) {
        spdlog::error("run {}: could not mark it aborted ({}); the next start will", result.run_id, e.what());
      }
    }
    source->stop();
    if (observer) observer->on_finished("aborted", progress());
    throw;
  }
  if (writer && !own_events.empty() && !(writer_thread && writer_thread->failed())) {
    daq::ReadBatch tail;
    tail.events = std::move(own_events);
    (void)queue.push(std::move(tail));
  }
  drain_writer();
  source->stop();
  result.backpressure_events = backpressure.events();
  result.read_paused_s = backpressure.paused_s();
  result.queue_high_water_bytes = queue.high_water_bytes();
  if (writer_thread && writer_thread->error()) {
    // Disk full, I/O error, a lock that never ended: what was committed stays; say how much.
    std::string why;
    try {
      std::rethrow_exception(writer_thread->error());
    } catch (const std::exception& e) {
      why = e.what();
    }
    const std::size_t width = std::max<std::size_t>(1, source->channels().size());
    const std::uint64_t kept = writer->samples_written() / width;
    std::string outcome = "the run is marked aborted";
    try {
      writer->finish(db::RunStatus::aborted);
    } catch (const std::exception&) {
      outcome = "the run stays 'running' until the next recorder marks it aborted";
    }
    if (log_file.is_open()) log_file.flush();
    if (observer) observer->on_finished("failed", progress());
    throw std::runtime_error(fmt::format(
        "recording into {} stopped: {}. Run {} keeps the {} samples committed before the failure ({} of {} read); {}",
        opt.db, why, result.run_id, kept, kept, result.samples, outcome));
  }
  if (!writer && !early_errors.empty() && !source->channels().empty()) create_run(source->channels(), resolution_s);
  drain_writer();
  if (writer) writer->finish(status == "complete" ? db::RunStatus::complete : db::RunStatus::aborted);
  if (log_file.is_open()) log_file.flush();
  result.status = writer ? status : "empty";
  if (observer) observer->on_finished(result.status, progress());
  result.stream_s = first_tick ? static_cast<double>(last_tick - *first_tick) * resolution_s : 0.0;
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace rigtwin::record
