#pragma once
// The recording loop behind `rigtwin daq record`: a daq::SampleSource into a db::SensorRunWriter,
// with an optional CSV copy, progress on stderr, and SIGINT/SIGTERM ending the run as aborted.
#include <cstdint>
#include <optional>
#include <string>

namespace rigtwin::app {

struct RecordOptions {
  std::string source;
  std::string db;
  std::optional<std::int64_t> experiment_id;
  std::optional<double> duration_s;  ///< of stream time (and wall time, for a silent source)
  std::string log_out;               ///< also write the samples to this CSV, if set
  bool quiet = false;                ///< no progress lines
};

struct RecordResult {
  std::int64_t run_id = 0;            ///< 0 if no run was created (nothing ever arrived)
  std::string status;                 ///< complete | aborted
  std::uint64_t samples = 0;          ///< ticks stored
  std::uint64_t values = 0;           ///< channel values stored
  std::uint64_t bad_lines = 0;
  std::uint64_t events = 0;
  double stream_s = 0.0;              ///< last tick - first tick (s)
  double wall_s = 0.0;
  int stale_runs_aborted = 0;
  int signal = 0;                     ///< SIGINT / SIGTERM that ended it, else 0
};

/// Records until the source finishes, --duration-s passes, or a signal arrives. A bad source
/// URI or replay header throws rigtwin::InputError before anything is written.
RecordResult record_run(const RecordOptions& options);

}  // namespace rigtwin::app
