#pragma once
// tcp:HOST:PORT?format=csv|fixed&connect_timeout_ms=1000&backoff_ms=50&backoff_max_ms=2000
// A Boost.Asio TCP client (it only connects; it never listens). A dropped or refused connection
// is retried with exponential back-off; the lost time shows up as reconnect and gap events.
#include "rigtwin/daq/detail/asio.hpp"

#include "rigtwin/daq/stream_source.hpp"

namespace rigtwin::daq {

class TcpSource final : public StreamSource {
 public:
  /// Throws rigtwin::InputError for a target without HOST:PORT or an unknown option.
  explicit TcpSource(SourceUri inUri);
  [[nodiscard]] const std::string& host() const noexcept { return mHost; }
  [[nodiscard]] const std::string& port() const noexcept { return mPort; }

 private:
  bool open_stream(std::chrono::steady_clock::time_point deadline, std::string& error) override;
  void close_stream() noexcept override;
  void async_read_some(std::array<char, 65536>& buffer, ReadHandler handler) override;
  void cancel_stream() noexcept override;

  std::string mHost;
  std::string mPort;
  std::chrono::milliseconds mConnectTimeout{1000};
  boost::asio::ip::tcp::socket mSocket;
};

}  // namespace rigtwin::daq
