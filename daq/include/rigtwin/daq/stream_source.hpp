#pragma once
// The part serial and TCP sources share: an Asio byte stream read with a deadline
// (async_read_some raced against a steady_timer), lines decoded by LineDecoder, and reconnection
// with exponential back-off when the device or peer goes away. Every loss and every reconnect
// is a `reconnect` event; the interval across it is judged as a possible gap.
#include "rigtwin/daq/detail/asio.hpp"
#include <array>
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include "rigtwin/daq/line_decoder.hpp"
#include "rigtwin/daq/source.hpp"

namespace rigtwin::daq {

struct Backoff {
  std::chrono::milliseconds initial{50};
  std::chrono::milliseconds max{2000};
};

class StreamSource : public SampleSource {
 public:
  StreamSource(SourceUri inUri, Backoff inBackoff);
  void start() override;
  ReadBatch read(std::chrono::milliseconds timeout) override;
  void stop() override;
  [[nodiscard]] std::vector<Channel> channels() const override { return mDecoder.channels(); }
  [[nodiscard]] double tick_resolution_s() const override { return mDecoder.tick_resolution_s(); }
  [[nodiscard]] LogMetadata metadata() const override { return mDecoder.metadata(); }
  [[nodiscard]] std::string uri() const override { return mUri.text; }
  [[nodiscard]] bool connected() const noexcept { return mConnected; }
  [[nodiscard]] int reconnects() const noexcept { return mReconnects; }

 protected:
  using ReadHandler = std::function<void(const boost::system::error_code&, std::size_t)>;
  /// Opens or connects, bounded by `deadline`; false with `error` set if it failed.
  virtual bool open_stream(std::chrono::steady_clock::time_point deadline, std::string& error) = 0;
  virtual void close_stream() noexcept = 0;
  virtual void async_read_some(std::array<char, 65536>& buffer, ReadHandler handler) = 0;
  virtual void cancel_stream() noexcept = 0;
  [[nodiscard]] std::int64_t event_tick() const noexcept { return mDecoder.last_tick().value_or(0); }

  boost::asio::io_context mIo;
  SourceUri mUri;

 private:
  void try_connect(std::chrono::steady_clock::time_point deadline, ReadBatch& out);
  void lose_connection(const std::string& why, ReadBatch& out);

  LineDecoder mDecoder;
  Backoff mBackoff;
  std::chrono::milliseconds mDelay;
  std::chrono::steady_clock::time_point mNextAttempt{};
  std::chrono::steady_clock::time_point mLostAt{};
  boost::asio::steady_timer mTimer;
  std::array<char, 65536> mBuffer{};
  bool mConnected = false;
  bool mEverConnected = false;
  bool mStopped = false;
  int mReconnects = 0;
  int mAttempts = 0;
};

}  // namespace rigtwin::daq
