// Gap, rate-change and out-of-order detection on integer ticks.
//
// An interval within 25 % of the nominal one is normal (sensor clocks jitter). A run of odd
// intervals is held as a candidate: if cConfirmIntervals of them agree (within 10 %) the sample
// rate has changed; if the run ends first and its intervals were long, samples were lost (a gap).
// Holding the decision for a few samples keeps a 10x slower rate from being reported as a gap.
#include "rigtwin/daq/timing_monitor.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

namespace rigtwin::daq {
namespace {
bool agrees(std::int64_t a, std::int64_t ref, double tolerance) {
  return std::abs(static_cast<double>(a - ref)) <= tolerance * static_cast<double>(ref);
}
}  // namespace

TimingMonitor::TimingMonitor(double inTickResolution_s, std::optional<std::int64_t> inNominalInterval_ticks)
    : mResolution_s(inTickResolution_s), mNominal(inNominalInterval_ticks.value_or(0)) {
  if (mNominal < 0 || mNominal > kMaxAbsTick) mNominal = 0;  // no sane rate: learn it instead
}

double TimingMonitor::rate_hz(std::int64_t inInterval) const {
  return 1.0 / (static_cast<double>(inInterval) * mResolution_s);
}

void TimingMonitor::report_gap(std::int64_t inFrom, std::int64_t inTo, std::vector<StreamEvent>& outEvents) const {
  const double span_s = static_cast<double>(inTo - inFrom) * mResolution_s;
  const auto missing = mNominal > 0 ? (inTo - inFrom) / mNominal - 1 : 0;
  outEvents.push_back({inFrom, EventKind::gap,
                       fmt::format("no samples for {:.6g} s (about {} missing)", span_s, missing)});
}

bool TimingMonitor::observe(std::int64_t inTick, std::vector<StreamEvent>& outEvents) {
  if (inTick > kMaxAbsTick || inTick < -kMaxAbsTick) {
    outEvents.push_back({inTick, EventKind::out_of_order,
                         fmt::format("time out of range: t = {:.9g} s", static_cast<double>(inTick) * mResolution_s)});
    return false;
  }
  if (!mLast) {
    mLast = inTick;
    return true;
  }
  const std::int64_t dt = inTick - *mLast;
  if (dt <= 0) {
    outEvents.push_back({inTick, EventKind::out_of_order,
                         fmt::format("time goes backwards: t = {:.9g} s after t = {:.9g} s",
                                     static_cast<double>(inTick) * mResolution_s,
                                     static_cast<double>(*mLast) * mResolution_s)});
    return false;
  }
  if (mDiscontinuity) {  // after a reconnect: one long interval is a gap, nothing else
    mDiscontinuity = false;
    if (mCandidateCount > 0 && mCandidateInterval * 2 > mNominal * 3) {
      report_gap(mCandidateStart, mCandidateStart + mCandidateInterval * mCandidateCount, outEvents);
    }
    mCandidateCount = 0;
    if (mNominal > 0 && dt * 2 > mNominal * 3) report_gap(*mLast, inTick, outEvents);
    mLast = inTick;
    return true;
  }
  if (mNominal == 0) {  // still learning the rate: intervals that agree with their running mean
    if (mLearnCount > 0 && agrees(dt, mLearnInterval / mLearnCount, 0.25)) {
      mLearnInterval += dt;
      ++mLearnCount;
    } else {
      mLearnInterval = dt;
      mLearnCount = 1;
    }
    if (mLearnCount >= cConfirmIntervals) mNominal = (mLearnInterval + mLearnCount / 2) / mLearnCount;
    mLast = inTick;
    return true;
  }
  if (agrees(dt, mNominal, 0.25)) {
    if (mCandidateCount > 0 && mCandidateInterval * 2 > mNominal * 3) {
      report_gap(mCandidateStart, *mLast, outEvents);
    }
    mCandidateCount = 0;
  } else if (mCandidateCount > 0 && agrees(dt, mCandidateInterval, 0.10)) {
    if (++mCandidateCount >= cConfirmIntervals) {
      outEvents.push_back({mCandidateStart, EventKind::rate_change,
                           fmt::format("sample rate changed from {:.6g} Hz to {:.6g} Hz", rate_hz(mNominal),
                                       rate_hz(mCandidateInterval))});
      mNominal = mCandidateInterval;
      mCandidateCount = 0;
    }
  } else {
    if (mCandidateCount > 0 && mCandidateInterval * 2 > mNominal * 3) {
      report_gap(mCandidateStart, *mLast, outEvents);
    }
    mCandidateStart = *mLast;
    mCandidateInterval = dt;
    mCandidateCount = 1;
  }
  mLast = inTick;
  return true;
}

void TimingMonitor::flush(std::vector<StreamEvent>& outEvents) {
  if (mCandidateCount > 0 && mLast && mCandidateInterval * 2 > mNominal * 3) {
    report_gap(mCandidateStart, *mLast, outEvents);
  }
  mCandidateCount = 0;
}

}  // namespace rigtwin::daq
