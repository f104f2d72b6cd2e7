#pragma once
// Sensor runs: every sample a DAQ source delivers, stored losslessly in the project's SQLite file
// (issue 4 "Recording"). Time is an integer tick count times a resolution (openDAQ-style), never a
// drifting float clock. Samples go in batched transactions under WAL: a batch is committed when it
// holds `batch_rows` ticks or its oldest row is `max_batch_age_s` old, so `kill -9` loses at most
// the last uncommitted batch (~0.25 s) and leaves the file consistent. A run left 'running' by a
// killed process is marked 'aborted' by mark_stale_runs_aborted() on the next start; a run whose
// recorder still lives (run_liveness.hpp) is not.
//
// Storage (see docs/schema.md for the measurement behind the choice): one row per (run, tick) in
// `sensor_samples`, the channel values packed in a BLOB of little-endian IEEE-754 doubles.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/db/run_liveness.hpp"
#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

struct SensorRunInfo {
  std::string source_uri;                   ///< e.g. "serial:/dev/ttyUSB0?baud=115200", "virtual:"
  std::optional<std::int64_t> experiment_id;///< experiments.id this run belongs to, if any
  std::vector<std::string> channels;        ///< "top.x", "top.y", ... any subset of the 9
  double tick_resolution_s = 1e-6;          ///< time = tick * tick_resolution_s (s)
  std::string metadata_json = "{}";         ///< free-form source metadata (rig, sensor, rate...)
};

enum class RunStatus { running, complete, aborted };

/// "running" / "complete" / "aborted".
[[nodiscard]] std::string_view to_string(RunStatus status) noexcept;
/// Inverse of to_string; throws rigtwin::InputError("status", ...) for anything else.
[[nodiscard]] RunStatus run_status_from_string(std::string_view text);

/// Writes one sensor run. Not thread-safe: one writer per thread, one Connection per writer
/// (a second writer on the same file uses its own Connection; WAL lets readers continue).
class SensorRunWriter {  // batched inserts in WAL; one transaction per batch
 public:
  /// Inserts the `sensor_runs` row (status 'running', started_at now) immediately, committed.
  /// Throws rigtwin::InputError for an empty or unknown channel list, duplicate channels, a
  /// non-positive tick resolution, invalid metadata or an unknown experiment id.
  SensorRunWriter(Connection& db, const SensorRunInfo& info, std::size_t batch_rows = 4096,
                  double max_batch_age_s = 0.2);
  SensorRunWriter(const SensorRunWriter&) = delete;
  SensorRunWriter& operator=(const SensorRunWriter&) = delete;
  ~SensorRunWriter();  ///< flushes; leaves status 'running' if finish() was not called

  [[nodiscard]] std::int64_t run_id() const noexcept { return mRunId; }

  /// One tick: values_m.size() must equal channels.size() (std::invalid_argument otherwise);
  /// values in metres; NaN = missing (stored and read back as NaN). Ticks need not be monotone
  /// nor unique (every sample is kept, in arrival order; out-of-order samples are the caller's
  /// to report via event()); load_sensor_run returns them sorted by tick (stable).
  void append(std::int64_t tick, std::span<const double> values_m);
  /// A malformed input line, kept raw with its 1-based line number and the reason.
  void quarantine(std::int64_t line_number, std::string_view raw, std::string_view reason);
  /// A stream event at `tick`: kind "gap", "reconnect", "out_of_order", ... and a detail text.
  void event(std::int64_t tick, std::string_view kind, std::string_view detail);
  void flush();                   ///< commit the pending batch now
  void finish(RunStatus status);  ///< flush + set status + ended_at; later appends throw

  [[nodiscard]] std::uint64_t samples_written() const noexcept { return mSamplesWritten; }  ///< committed channel values
  [[nodiscard]] std::uint64_t quarantined() const noexcept { return mQuarantined; }         ///< committed + pending lines

 private:
  void maybe_flush();

  Connection& mDb;
  std::int64_t mRunId = 0;
  std::size_t mChannels = 0;
  std::size_t mBatchRows;
  std::chrono::steady_clock::duration mMaxBatchAge;
  std::chrono::steady_clock::time_point mBatchStart{};
  bool mFinished = false;
  Statement mInsertSample;
  Statement mInsertQuarantine;
  Statement mInsertEvent;
  Statement mTouchRun;
  RunLivenessLock mLiveness;  // held while this writer records (released by finish / destruction)
  // The pending batch, kept in memory and written in one transaction by flush().
  std::vector<std::int64_t> mTicks;
  std::vector<double> mValues;  // row-major mTicks.size() x mChannels
  struct PendingLine { std::int64_t line_number; std::string raw, reason; };
  struct PendingEvent { std::int64_t tick; std::string kind, detail; };
  std::vector<PendingLine> mPendingLines;
  std::vector<PendingEvent> mPendingEvents;
  std::vector<unsigned char> mBlob;  // scratch for packing one row
  std::uint64_t mSamplesWritten = 0;
  std::uint64_t mQuarantined = 0;
};

struct SensorRunData {
  std::int64_t run_id = 0;
  SensorRunInfo info;
  RunStatus status = RunStatus::running;
  std::vector<std::int64_t> ticks;  ///< ascending tick order
  std::vector<double> values_m;     ///< row-major, ticks.size() x channels; NaN = missing
  std::uint64_t quarantined = 0;    ///< number of quarantined lines

  /// Sample times in seconds: tick x tick_resolution_s, so t = 0 is tick 0 of the source's clock
  /// (time_s = 0 of a replayed log, the start of a virtual rig), not the run's first sample. The
  /// one conversion every reader uses (daq analyze --run, the twin, the report, the demo), so a
  /// phase means the same everywhere and a run analyses as the log it was recorded from.
  [[nodiscard]] std::vector<double> times_s() const;
  /// Channel `c`'s column (NaN = missing).
  [[nodiscard]] std::vector<double> channel_values_m(std::size_t c) const;
};

struct SensorRunEvent {
  std::int64_t tick = 0;
  std::string kind, detail;
};

struct QuarantinedLine {
  std::int64_t line_number = 0;
  std::string raw, reason;
};

/// One line of list_sensor_runs().
struct SensorRunSummary {
  std::int64_t run_id = 0;
  std::string source_uri;
  std::optional<std::int64_t> experiment_id;
  std::vector<std::string> channels;
  double tick_resolution_s = 0.0;
  RunStatus status = RunStatus::running;
  std::string started_at;  ///< UTC ISO-8601
  std::string ended_at;    ///< UTC ISO-8601, empty while running / if killed
  std::uint64_t tick_count = 0;  ///< rows (ticks) stored
  std::uint64_t quarantined = 0;
  std::uint64_t events = 0;
};

/// Loads a run. Throws rigtwin::InputError("--run", "sensor run 42 not found") for an unknown id.
[[nodiscard]] SensorRunData load_sensor_run(Connection& db, std::int64_t run_id);
/// All runs, by id ascending.
[[nodiscard]] std::vector<SensorRunSummary> list_sensor_runs(Connection& db);
/// The rows of a run stored after `after_seq` (arrival order), at most `max_rows`: what a reader
/// following another process's recording (WAL: it sees each committed batch) has not seen yet.
struct SensorSampleChunk {
  std::vector<std::int64_t> ticks;  ///< arrival order (not sorted)
  std::vector<double> values_m;     ///< row-major, ticks.size() x channels
  std::int64_t last_seq = -1;       ///< pass as after_seq next time; unchanged when nothing is new
};
/// Where a run stands, cheaply (index lookups only, no scan of its samples): for a reader that
/// follows it while another process records.
struct SensorRunProgress {
  std::int64_t run_id = 0;
  SensorRunInfo info;
  RunStatus status = RunStatus::running;
  std::int64_t last_seq = -1;        ///< of the newest committed sample; -1 when none
  std::uint64_t quarantined = 0;
  std::uint64_t events = 0;
  std::uint64_t gaps = 0;            ///< gap and dropout events
  std::uint64_t reconnects = 0;
  std::uint64_t backpressure_events = 0;
};
/// Throws rigtwin::InputError("--run", "sensor run 42 not found") for an unknown id.
[[nodiscard]] SensorRunProgress sensor_run_progress(Connection& db, std::int64_t run_id);
/// The newest run's id (the largest), or nullopt in a file with none.
[[nodiscard]] std::optional<std::int64_t> newest_sensor_run(Connection& db);
/// `channels` is the run's channel count (checked against each row). Throws db::Error for a row
/// of the wrong size (a corrupt file).
[[nodiscard]] SensorSampleChunk load_sensor_samples_after(Connection& db, std::int64_t run_id, std::size_t channels,
                                                          std::int64_t after_seq, std::size_t max_rows);
[[nodiscard]] std::vector<SensorRunEvent> load_sensor_run_events(Connection& db, std::int64_t run_id);
[[nodiscard]] std::vector<QuarantinedLine> load_quarantined_lines(Connection& db, std::int64_t run_id);
/// Marks every run still 'running' whose recorder is gone (killed, crashed, powered off) as
/// 'aborted', with an 'aborted' event naming the recorder's pid, host and last commit; returns
/// how many. Runs with a live recorder (run_liveness.hpp: a kernel lock, in this or any other
/// process) are left alone, so two recorders on one file never abort each other's runs.
int mark_stale_runs_aborted(Connection& db);
/// Ids of the runs still 'running' whose recorder is alive (`live`) or gone (`!live`).
[[nodiscard]] std::vector<std::int64_t> running_runs(Connection& db, bool live);

}  // namespace rigtwin::db
