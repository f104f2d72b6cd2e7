#pragma once
// serial:/dev/ttyUSB0?baud=115200&parity=none|odd|even&data_bits=8&stop_bits=1|1.5|2
//        &flow=none|software|hardware&format=csv|fixed&reopen_ms=50&reopen_max_ms=2000
// A Boost.Asio serial_port. When the device vanishes (USB unplugged, the far end of a pty
// closed) the port is reopened with exponential back-off; each loss and reopen is an event.
#include "rigtwin/daq/detail/asio.hpp"

#include "rigtwin/daq/stream_source.hpp"

namespace rigtwin::daq {

struct SerialSettings {
  unsigned baud = 115200;
  unsigned data_bits = 8;
  boost::asio::serial_port_base::parity::type parity = boost::asio::serial_port_base::parity::none;
  boost::asio::serial_port_base::stop_bits::type stop_bits = boost::asio::serial_port_base::stop_bits::one;
  boost::asio::serial_port_base::flow_control::type flow = boost::asio::serial_port_base::flow_control::none;
};

class SerialSource final : public StreamSource {
 public:
  /// Throws rigtwin::InputError for an unknown or bad option.
  explicit SerialSource(SourceUri inUri);
  [[nodiscard]] const SerialSettings& settings() const noexcept { return mSettings; }

 private:
  bool open_stream(std::chrono::steady_clock::time_point deadline, std::string& error) override;
  void close_stream() noexcept override;
  void async_read_some(std::array<char, 65536>& buffer, ReadHandler handler) override;
  void cancel_stream() noexcept override;

  SerialSettings mSettings;
  boost::asio::serial_port mPort;
};

}  // namespace rigtwin::daq
