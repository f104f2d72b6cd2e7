#pragma once
// What the live page shows (issue 17 "Live at the rig"), kept up to date by whoever has the
// samples (the recorder, or a follower of another process's run) and read by the HTTP server:
//   - the last few seconds of each channel, decimated for drawing (min and max per time bucket,
//     so a peak is never lost between two drawn points), never the whole run;
//   - the rolling sine fit per channel over a sliding window: the same IEEE 1057 four-parameter
//     estimator as `daq analyze` (daq/sine_fit.hpp), A +- u, f +- u, phi +- u referred to t = 0 of
//     the run's time axis, and Gamma (seed paper Eq. 17) with its u propagated from A and f;
//   - the recorder's health (samples read and committed, quarantined lines, gaps, reconnects,
//     backpressure, the write queue);
//   - the live twin, as the caller sets it (a prediction with its u from the fits, or a note why
//     there is none).
// Writers and readers are on different threads: everything is under one mutex, the writers only
// append (amortised O(rows)) and the fits run on the reader's side, outside the lock, at most once
// per `refresh` however many clients ask, so a page open in five browsers costs one fit per channel
// per refresh and never holds up a recording.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rigtwin/daq/channel.hpp"
#include "rigtwin/daq/sample.hpp"

namespace rigtwin::monitor {

struct LiveStatusOptions {
  double fit_window_s = 2.0;     ///< the rolling fit's window: the newest this-many seconds of stream time
  double trace_window_s = 1.0;   ///< the traces drawn: the newest this-many seconds
  std::size_t trace_buckets = 300;  ///< per channel; each bucket gives its min and max (<= 2 points)
  std::chrono::milliseconds refresh{100};  ///< status JSON (and the fits) computed at most this often
};

/// The recorder's side of the health panel, set as it goes (RecordProgress in the recorder).
struct RecorderHealth {
  std::string state = "waiting";  ///< waiting | recording | following | complete | aborted | failed
  std::string source;             ///< the source URI, or the file followed
  std::int64_t run_id = 0;        ///< 0 until the run exists
  std::uint64_t samples_read = 0;     ///< ticks read from the source
  std::uint64_t samples_stored = 0;   ///< ticks committed to the database
  std::uint64_t quarantined = 0;      ///< lines that could not be parsed, kept raw
  std::uint64_t events = 0;           ///< stream events of any kind
  std::uint64_t gaps = 0;             ///< of which gaps (and dropouts)
  std::uint64_t reconnects = 0;       ///< of which reconnects
  std::uint64_t backpressure_events = 0;
  double read_paused_s = 0.0;         ///< time reading waited for the database
  double queue_mib = 0.0;             ///< the write queue now
};

class LiveStatus {
 public:
  explicit LiveStatus(LiveStatusOptions options = {});

  /// A new run: clears the buffers; `channels` are the columns of every later block.
  void start_run(std::int64_t run_id, const std::vector<daq::Channel>& channels, double tick_resolution_s);
  /// Appends the first `rows` rows of `block` (its channels must be start_run's; other blocks
  /// are ignored). Old rows beyond the longer window are let go.
  void add_samples(const daq::SampleBlock& block, std::size_t rows);
  void add_samples(const daq::SampleBlock& block) { add_samples(block, block.rows()); }
  void set_health(const RecorderHealth& health);
  /// The `twin` object of the status, as the caller computes it (see docs/monitor.md).
  void set_twin(nlohmann::json twin);
  /// Computes the `twin` object from the status's `channels` array (the fits) at each refresh,
  /// on the reader's side; while set it replaces set_twin's object. Called from one thread at a
  /// time; an exception it throws becomes the twin's note. Empty: none.
  using TwinFunction = std::function<nlohmann::json(const nlohmann::json& channels)>;
  void set_twin_function(TwinFunction twin);

  /// The status object (docs/monitor.md "GET /api/status"), as JSON text; cached for `refresh`.
  /// Thread-safe.
  [[nodiscard]] std::string json();
  /// The same, uncached and parsed (tests).
  [[nodiscard]] nlohmann::json compute();

 private:
  struct Snapshot;
  [[nodiscard]] Snapshot snapshot() const;

  LiveStatusOptions mOptions;
  mutable std::mutex mMutex;  // guards everything below
  std::int64_t mRunId = 0;
  std::vector<daq::Channel> mChannels;
  double mTickResolution_s = daq::kDefaultTickResolution_s;
  std::deque<std::int64_t> mTicks;
  std::deque<double> mValues;  // row-major, mChannels.size() per tick
  RecorderHealth mHealth;
  nlohmann::json mTwin;
  TwinFunction mTwinFunction;
  std::int64_t mLatestReceivedUnixMs = 0;  // wall time the newest sample reached us

  std::mutex mCacheMutex;  // guards the cache; taken before mMutex, never inside it
  std::string mCachedJson;
  std::chrono::steady_clock::time_point mCachedAt{};
};

}  // namespace rigtwin::monitor
