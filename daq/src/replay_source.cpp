// Replay of a recorded log, paced or as fast as possible.
#include "rigtwin/daq/replay_source.hpp"

#include <algorithm>
#include <thread>

#include <fmt/format.h>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {

using Clock = std::chrono::steady_clock;

ReplaySource::ReplaySource(SourceUri inUri) : mUri(std::move(inUri)), mParser(mUri.target) {
  mUri.require_known({"speed", "block_rows"});
  if (mUri.target.empty()) throw InputError("--source", "replay: needs a file, e.g. replay:run.csv");
  const std::string speed = mUri.get_or("speed", "max");
  if (speed != "max") {
    const double s = mUri.number("speed", 1.0);
    if (s <= 0.0) throw InputError(mUri.where("speed"), fmt::format("expected a factor > 0 or max, got '{}'", speed));
    mSpeed = s;
  }
  const double rows = mUri.number("block_rows", 4096);
  if (rows < 1 || rows > 1e7) throw InputError(mUri.where("block_rows"), "expected 1..1e7");
  mBlockRows = static_cast<std::size_t>(rows);
}

bool ReplaySource::read_line() {
  if (mEof || !std::getline(mIn, mLine)) {
    mEof = true;
    return false;
  }
  return true;
}

void ReplaySource::start() {
  mIn.open(mUri.target, std::ios::binary);
  if (!mIn) throw InputError(mUri.target, "cannot open the replay file");
  // Up to and including the header, so channels() and metadata() are known after start().
  while (!mParser.has_header() && read_line()) {
    mParser.feed(mLine, mPending);
    if (!mPending.errors.empty()) {  // a row before the header: this is no log of ours
      throw InputError(fmt::format("{}:{}", mUri.target, mPending.errors.front().line_number),
                       "expected the header line time_s,<table>.<axis>_mm,... before the first row");
    }
  }
  if (!mParser.has_header()) throw InputError(mUri.target, "no header line (time_s,<table>.<axis>_mm,...) in the file");
}

void ReplaySource::stop() {
  mStopped = true;
  mIn.close();
}

ReadBatch ReplaySource::read(std::chrono::milliseconds timeout) {
  ReadBatch out;
  if (mStopped) {
    out.finished = true;
    return out;
  }
  // Parse up to a block's worth of lines beyond what is pending.
  while (mPending.samples.rows() < mBlockRows && mPending.errors.size() < mBlockRows && read_line()) {
    mParser.feed(mLine, mPending);
  }
  if (mEof) mParser.finish(mPending);
  if (!mSpeed) {
    out = std::move(mPending);
    mPending = ReadBatch{};
    out.finished = mEof;
    return out;
  }
  // Paced: hand over the rows that are due by now, waiting (up to the timeout) for the next one.
  const auto deadline = Clock::now() + timeout;
  if (!mPacingStarted && mPending.samples.rows() > 0) {
    mPacingStarted = true;
    mFirstTick = mPending.samples.ticks.front();
    mWallStart = Clock::now();
  }
  const auto& s = mPending.samples;
  auto due_at = [&](std::int64_t tick) {
    const double t = static_cast<double>(tick - mFirstTick) * s.tick_resolution_s / *mSpeed;
    return mWallStart + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
  };
  if (s.rows() > 0 && due_at(s.ticks.front()) > Clock::now()) {
    std::this_thread::sleep_until(std::min(deadline, due_at(s.ticks.front())));
  }
  const auto now = Clock::now();
  std::size_t n = 0;
  while (n < s.rows() && due_at(s.ticks[n]) <= now) ++n;
  out.events = std::move(mPending.events);  // events and bad lines need no pacing
  out.errors = std::move(mPending.errors);
  mPending.events.clear();
  mPending.errors.clear();
  if (n > 0) {
    out.samples.channels = s.channels;
    out.samples.tick_resolution_s = s.tick_resolution_s;
    out.samples.ticks.assign(s.ticks.begin(), s.ticks.begin() + static_cast<std::ptrdiff_t>(n));
    const auto w = static_cast<std::ptrdiff_t>(s.width());
    out.samples.values_m.assign(s.values_m.begin(), s.values_m.begin() + static_cast<std::ptrdiff_t>(n) * w);
    mPending.samples.ticks.erase(mPending.samples.ticks.begin(), mPending.samples.ticks.begin() + static_cast<std::ptrdiff_t>(n));
    mPending.samples.values_m.erase(mPending.samples.values_m.begin(),
                                    mPending.samples.values_m.begin() + static_cast<std::ptrdiff_t>(n) * w);
  }
  out.finished = mEof && mPending.samples.rows() == 0;
  return out;
}

}  // namespace rigtwin::daq
