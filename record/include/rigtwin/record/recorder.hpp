#pragma once
// The recording loop behind `rigtwin daq record`: a daq::SampleSource into a db::SensorRunWriter,
// with an optional CSV copy, progress on stderr, and SIGINT/SIGTERM ending the run as aborted.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/daq/channel.hpp"
#include "rigtwin/daq/sample.hpp"

namespace rigtwin::record {

/// Where a recording stands, for whoever watches it (the live monitor, issue 17).
struct RecordProgress {
  std::int64_t run_id = 0;
  std::uint64_t samples_read = 0;      ///< ticks read from the source (and queued)
  std::uint64_t samples_stored = 0;    ///< ticks committed to the database
  std::uint64_t bad_lines = 0;
  std::uint64_t events = 0;
  std::uint64_t gaps = 0;              ///< gap and dropout events
  std::uint64_t reconnects = 0;
  std::uint64_t backpressure_events = 0;
  double read_paused_s = 0.0;
  std::size_t queue_bytes = 0;
};

/// Watches a recording from the reading thread. Every call must be quick and must not throw
/// (a throw ends the recording as aborted, like any failure of the loop): the monitor copies the
/// rows into its own buffer under a mutex and returns. The samples reach on_samples before they
/// are queued for the database, so what is shown is never behind what is stored.
class RecordObserver {
 public:
  virtual ~RecordObserver() = default;
  /// The run exists (its id, its channels in column order).
  virtual void on_run_started(std::int64_t run_id, const std::vector<daq::Channel>& channels,
                              double tick_resolution_s) = 0;
  /// The rows of a batch that will be recorded (already cut at --duration-s).
  virtual void on_samples(const daq::SampleBlock& block, std::size_t rows) = 0;
  /// After every read of the source (at least ten times a second).
  virtual void on_progress(const RecordProgress& progress) = 0;
  /// The loop has ended and the run is closed: complete | aborted | failed | empty.
  virtual void on_finished(const std::string& status, const RecordProgress& progress) = 0;
};

/// The key of a run's metadata under which the sensor records applied to it are stored (a JSON
/// array as a string). A source whose own metadata has it carries calibrated values already.
inline constexpr const char* kSensorCalibrationKey = "sensor_calibration";

/// A sensor record to apply while recording: calibrated = gain * raw + offset_m on `channel`.
struct ChannelCalibration {
  std::string channel;      ///< "top.x"
  double gain = 1.0;        ///< dimensionless
  double offset_m = 0.0;
  std::string record_json;  ///< the record as stored with the run (one JSON object)
};

struct RecordOptions {
  std::string source;
  std::string db;
  std::optional<std::int64_t> experiment_id;
  std::optional<double> duration_s;  ///< of stream time (and wall time, for a silent source)
  std::string log_out;               ///< also write the samples to this CSV, if set
  bool quiet = false;                ///< no progress lines
  std::size_t queue_bytes = std::size_t{64} << 20;  ///< read-ahead between source and database
  int busy_timeout_ms = 5000;        ///< wait this long for another process's write lock at start
  RecordObserver* observer = nullptr;  ///< watches the recording (not owned), if set
  /// Applied to the channels they name before the values reach the observer, the database and
  /// the CSV copy; the applied ones are stored in the run's metadata under kSensorCalibrationKey.
  /// Refused (InputError "sensor_calibration", nothing recorded) when the source's metadata has
  /// that key already, or when none names a channel of the source.
  std::vector<ChannelCalibration> calibrations;
};

struct RecordResult {
  std::int64_t run_id = 0;            ///< 0 if no run was created (nothing ever arrived)
  std::string status;                 ///< complete | aborted
  std::uint64_t samples = 0;          ///< ticks stored
  std::uint64_t values = 0;           ///< channel values stored
  std::uint64_t bad_lines = 0;
  std::uint64_t events = 0;
  std::uint64_t gaps = 0;             ///< gap and dropout events among them
  std::uint64_t reconnects = 0;
  double stream_s = 0.0;              ///< last tick - first tick (s)
  double wall_s = 0.0;
  int stale_runs_aborted = 0;
  int signal = 0;                     ///< SIGINT / SIGTERM that ended it, else 0
  std::uint64_t backpressure_events = 0;  ///< times the write queue filled and reading paused
  double read_paused_s = 0.0;         ///< total time reading waited for the database
  std::size_t queue_high_water_bytes = 0;
};

/// Records until the source finishes, --duration-s passes, or a signal arrives. A bad source
/// URI or replay header throws rigtwin::InputError before anything is written. The source is
/// read on this thread and written on another, through a bounded queue (daq/batch_queue.hpp):
/// a database slower than the source fills it, and then reading pauses — reported as a
/// `backpressure` event and a warning, never a silent drop. A database locked by another
/// process mid-run is waited out (warnings; the queue absorbs the stall). A write failure (disk
/// full, I/O error) stops the run with std::runtime_error saying how many samples are kept.
RecordResult record_run(const RecordOptions& options);

}  // namespace rigtwin::record
