// Serial port source (Boost.Asio serial_port).
#include "rigtwin/daq/serial_source.hpp"


#include <fmt/format.h>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

using boost::asio::serial_port_base;

Backoff backoff_from(const SourceUri& uri) {
  Backoff b;
  b.initial = std::chrono::milliseconds(static_cast<long>(uri.number("reopen_ms", 50)));
  b.max = std::chrono::milliseconds(static_cast<long>(uri.number("reopen_max_ms", 2000)));
  if (b.initial.count() <= 0 || b.max < b.initial) {
    throw InputError(uri.where("reopen_ms"), "need 0 < reopen_ms <= reopen_max_ms");
  }
  return b;
}

SerialSettings settings_from(const SourceUri& uri) {
  for (const auto& [k, v] : uri.query) {
    if (!LineDecoder::is_decoder_key(k) && k != "baud" && k != "parity" && k != "data_bits" && k != "stop_bits" &&
        k != "flow" && k != "reopen_ms" && k != "reopen_max_ms") {
      throw InputError(uri.where(k), fmt::format("unknown serial option '{}' (baud, parity, data_bits, stop_bits, "
                                                 "flow, reopen_ms, reopen_max_ms, format, ...)", k));
    }
  }
  if (uri.target.empty()) throw InputError("--source", "serial: needs a device, e.g. serial:/dev/ttyUSB0");
  SerialSettings s;
  const double baud = uri.number("baud", 115200);
  if (baud < 50 || baud > 4e6 || baud != static_cast<double>(static_cast<unsigned>(baud))) {
    throw InputError(uri.where("baud"), fmt::format("expected a baud rate such as 115200, got {}", baud));
  }
  s.baud = static_cast<unsigned>(baud);
  const double bits = uri.number("data_bits", 8);
  if (bits < 5 || bits > 8 || bits != static_cast<double>(static_cast<unsigned>(bits))) {
    throw InputError(uri.where("data_bits"), fmt::format("expected 5..8, got {}", bits));
  }
  s.data_bits = static_cast<unsigned>(bits);
  const std::string parity = uri.get_or("parity", "none");
  if (parity == "none") s.parity = serial_port_base::parity::none;
  else if (parity == "odd") s.parity = serial_port_base::parity::odd;
  else if (parity == "even") s.parity = serial_port_base::parity::even;
  else throw InputError(uri.where("parity"), fmt::format("expected none|odd|even, got '{}'", parity));
  const std::string stop = uri.get_or("stop_bits", "1");
  if (stop == "1") s.stop_bits = serial_port_base::stop_bits::one;
  else if (stop == "1.5") s.stop_bits = serial_port_base::stop_bits::onepointfive;
  else if (stop == "2") s.stop_bits = serial_port_base::stop_bits::two;
  else throw InputError(uri.where("stop_bits"), fmt::format("expected 1|1.5|2, got '{}'", stop));
  const std::string flow = uri.get_or("flow", "none");
  if (flow == "none") s.flow = serial_port_base::flow_control::none;
  else if (flow == "software") s.flow = serial_port_base::flow_control::software;
  else if (flow == "hardware") s.flow = serial_port_base::flow_control::hardware;
  else throw InputError(uri.where("flow"), fmt::format("expected none|software|hardware, got '{}'", flow));
  return s;
}

}  // namespace

SerialSource::SerialSource(SourceUri inUri)
    : StreamSource(inUri, backoff_from(inUri)), mSettings(settings_from(mUri)),
      mPort(mIo) {}

bool SerialSource::open_stream(std::chrono::steady_clock::time_point /*deadline*/, std::string& error) {
  boost::system::error_code ec;
  mPort.open(mUri.target, ec);
  if (ec) {
    error = ec.message();
    return false;
  }
  // set_option may fail on a device that vanished between open and now; treat it as not open.
  mPort.set_option(serial_port_base::baud_rate(mSettings.baud), ec);
  if (!ec) mPort.set_option(serial_port_base::character_size(mSettings.data_bits), ec);
  if (!ec) mPort.set_option(serial_port_base::parity(mSettings.parity), ec);
  if (!ec) mPort.set_option(serial_port_base::stop_bits(mSettings.stop_bits), ec);
  if (!ec) mPort.set_option(serial_port_base::flow_control(mSettings.flow), ec);
  if (ec) {
    error = "configuring the port: " + ec.message();
    close_stream();
    return false;
  }
  return true;
}

void SerialSource::close_stream() noexcept {
  boost::system::error_code ec;
  mPort.close(ec);
}

void SerialSource::cancel_stream() noexcept {
  boost::system::error_code ec;
  mPort.cancel(ec);
}

void SerialSource::async_read_some(std::array<char, 65536>& buffer, ReadHandler handler) {
  mPort.async_read_some(boost::asio::buffer(buffer), std::move(handler));
}

}  // namespace rigtwin::daq
