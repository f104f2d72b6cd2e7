#pragma once
// Watches the spacing of sample ticks and reports what a recording must remember about it:
// gaps (samples missing), sample-rate changes and time going backwards. Shared by every source
// so a serial, TCP or replayed stream is judged the same way.
#include <cstdint>
#include <optional>
#include <vector>

#include "rigtwin/daq/sample.hpp"

namespace rigtwin::daq {

/// The largest tick magnitude a stream may carry: 2^60 ticks (36 000 years at 1 µs). Parsers
/// reject times beyond it, so every difference, sum and small multiple of ticks the monitor
/// forms fits in 64 bits (found by fuzz/fuzz_log_line and fuzz_fixed_width: signed overflow).
inline constexpr std::int64_t kMaxAbsTick = std::int64_t{1} << 60;

class TimingMonitor {
 public:
  /// @param inTickResolution_s s per tick, to word events in Hz and s
  /// @param inNominalInterval_ticks expected spacing if known (e.g. from `sample_rate_hz`
  ///        metadata); otherwise it is learnt from the first consistent intervals. One outside
  ///        1 ... kMaxAbsTick counts as unknown.
  explicit TimingMonitor(double inTickResolution_s = kDefaultTickResolution_s,
                         std::optional<std::int64_t> inNominalInterval_ticks = std::nullopt);

  /// Judges the next sample's tick. Returns false (and appends an out_of_order event) if the
  /// tick does not increase or lies beyond ±kMaxAbsTick: the caller must not store that row. Gap and rate-change
  /// events are appended once they are certain, which may be a few samples later; their tick is
  /// where they began.
  bool observe(std::int64_t inTick, std::vector<StreamEvent>& outEvents);
  /// End of stream: reports a gap still waiting for confirmation.
  void flush(std::vector<StreamEvent>& outEvents);
  /// A reconnect: the next interval may be anything; report it as a gap if it is long.
  void note_discontinuity() noexcept { mDiscontinuity = true; }

  [[nodiscard]] std::optional<std::int64_t> nominal_interval_ticks() const noexcept {
    return mNominal > 0 ? std::optional<std::int64_t>(mNominal) : std::nullopt;
  }
  [[nodiscard]] std::optional<std::int64_t> last_tick() const noexcept { return mLast; }

  /// Consecutive agreeing intervals needed to learn a rate or accept a new one.
  static constexpr int cConfirmIntervals = 4;

 private:
  void report_gap(std::int64_t inFrom, std::int64_t inTo, std::vector<StreamEvent>& outEvents) const;
  [[nodiscard]] double rate_hz(std::int64_t inInterval) const;

  double mResolution_s;
  std::int64_t mNominal = 0;           // learnt or given interval (ticks); 0 = unknown
  std::optional<std::int64_t> mLast;   // last accepted tick
  bool mDiscontinuity = false;
  // A run of intervals that disagree with the nominal one: a gap, or the start of a new rate.
  std::int64_t mCandidateStart = 0;    // tick where the odd run began
  std::int64_t mCandidateInterval = 0; // its first interval
  int mCandidateCount = 0;
  // Learning: the intervals seen before a nominal one is known.
  std::int64_t mLearnInterval = 0;  // sum of the agreeing intervals
  int mLearnCount = 0;
};

}  // namespace rigtwin::daq
