// Deadline-bounded reads and reconnection for the serial and TCP sources.
#include "rigtwin/daq/stream_source.hpp"

#include <spdlog/spdlog.h>
#include <algorithm>
#include <thread>

#include <fmt/format.h>

namespace rigtwin::daq {

using Clock = std::chrono::steady_clock;

StreamSource::StreamSource(SourceUri inUri, Backoff inBackoff)
    : mUri(std::move(inUri)), mDecoder(LineDecoder::from_uri(mUri)), mBackoff(inBackoff),
      mDelay(inBackoff.initial), mTimer(mIo) {}

void StreamSource::start() {
  mStopped = false;
  ReadBatch ignored;  // nothing can be lost before the first connection
  try_connect(Clock::now() + std::chrono::milliseconds(1000), ignored);
}

void StreamSource::stop() {
  mStopped = true;
  if (mConnected) close_stream();
  mConnected = false;
}

void StreamSource::try_connect(Clock::time_point deadline, ReadBatch& out) {
  ++mAttempts;
  std::string error;
  if (open_stream(deadline, error)) {
    mConnected = true;
    if (mEverConnected) {
      ++mReconnects;
      const double down_s = std::chrono::duration<double>(Clock::now() - mLostAt).count();
      out.events.push_back({event_tick(), EventKind::reconnect,
                            fmt::format("reconnected to {} after {:.3f} s ({} attempts)", mUri.target, down_s,
                                        mAttempts)});
      spdlog::info("{}: reconnected after {:.3f} s", mUri.text, down_s);
    }
    mEverConnected = true;
    mAttempts = 0;
    mDelay = mBackoff.initial;
    return;
  }
  // Exponential back-off so a missing device or refused port is not hammered.
  mNextAttempt = Clock::now() + mDelay;
  spdlog::debug("{}: open failed ({}), next try in {} ms", mUri.text, error, mDelay.count());
  mDelay = std::min(mDelay * 2, mBackoff.max);
}

void StreamSource::lose_connection(const std::string& why, ReadBatch& out) {
  close_stream();
  mConnected = false;
  mLostAt = Clock::now();
  mDecoder.connection_lost(out);
  out.events.push_back({event_tick(), EventKind::reconnect, fmt::format("device vanished: {}", why)});
  spdlog::warn("{}: connection lost ({}), reconnecting", mUri.text, why);
  mDelay = mBackoff.initial;
  mNextAttempt = mLostAt + mDelay;
}

ReadBatch StreamSource::read(std::chrono::milliseconds timeout) {
  ReadBatch out;
  const auto deadline = Clock::now() + timeout;
  while (out.empty() && !mStopped) {
    const auto now = Clock::now();
    if (now >= deadline) break;
    if (!mConnected) {
      if (now < mNextAttempt) {
        std::this_thread::sleep_until(std::min(mNextAttempt, deadline));
        continue;
      }
      try_connect(deadline, out);
      continue;
    }
    // One read raced against the deadline: whichever finishes first cancels the other.
    bool read_done = false;
    boost::system::error_code read_error;
    std::size_t received = 0;
    async_read_some(mBuffer, [&](const boost::system::error_code& ec, std::size_t n) {
      read_done = true;
      read_error = ec;
      received = n;
      mTimer.cancel();
    });
    mTimer.expires_at(deadline);
    mTimer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec && !read_done) cancel_stream();
    });
    mIo.restart();
    mIo.run();
    if (received > 0) mDecoder.feed_bytes(std::string_view(mBuffer.data(), received), out);
    if (read_error == boost::asio::error::operation_aborted) break;  // deadline
    if (read_error) lose_connection(read_error.message(), out);
  }
  if (mStopped) {
    mDecoder.finish(out);
    out.finished = true;
  }
  return out;
}

}  // namespace rigtwin::daq
