// TCP client source (Boost.Asio). Connects with a deadline; never listens.
#include "rigtwin/daq/tcp_source.hpp"


#include <fmt/format.h>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

Backoff backoff_from(const SourceUri& uri) {
  for (const auto& [k, v] : uri.query) {
    if (!LineDecoder::is_decoder_key(k) && k != "connect_timeout_ms" && k != "backoff_ms" && k != "backoff_max_ms") {
      throw InputError(uri.where(k), fmt::format("unknown tcp option '{}' (connect_timeout_ms, backoff_ms, "
                                                 "backoff_max_ms, format, ...)", k));
    }
  }
  Backoff b;
  b.initial = std::chrono::milliseconds(static_cast<long>(uri.number("backoff_ms", 50)));
  b.max = std::chrono::milliseconds(static_cast<long>(uri.number("backoff_max_ms", 2000)));
  if (b.initial.count() <= 0 || b.max < b.initial) {
    throw InputError(uri.where("backoff_ms"), "need 0 < backoff_ms <= backoff_max_ms");
  }
  return b;
}

}  // namespace

TcpSource::TcpSource(SourceUri inUri) : StreamSource(inUri, backoff_from(inUri)), mSocket(mIo) {
  const auto colon = mUri.target.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == mUri.target.size()) {
    throw InputError("--source", fmt::format("tcp: expected tcp:HOST:PORT, got '{}'", mUri.text));
  }
  mHost = mUri.target.substr(0, colon);
  if (mHost.size() > 2 && mHost.front() == '[' && mHost.back() == ']') mHost = mHost.substr(1, mHost.size() - 2);
  mPort = mUri.target.substr(colon + 1);
  const double timeout = mUri.number("connect_timeout_ms", 1000);
  if (timeout <= 0) throw InputError(mUri.where("connect_timeout_ms"), "must be > 0");
  mConnectTimeout = std::chrono::milliseconds(static_cast<long>(timeout));
}

bool TcpSource::open_stream(std::chrono::steady_clock::time_point deadline, std::string& error) {
  namespace asio = boost::asio;
  boost::system::error_code ec;
  asio::ip::tcp::resolver resolver(mIo);
  const auto endpoints = resolver.resolve(mHost, mPort, ec);
  if (ec) {
    error = "resolving " + mHost + ": " + ec.message();
    return false;
  }
  // Connect raced against a timer, like the reads.
  bool done = false;
  boost::system::error_code connect_error = asio::error::timed_out;
  asio::steady_timer timer(mIo);
  asio::async_connect(mSocket, endpoints, [&](const boost::system::error_code& e, const asio::ip::tcp::endpoint&) {
    done = true;
    connect_error = e;
    timer.cancel();
  });
  timer.expires_at(std::min(deadline, std::chrono::steady_clock::now() + mConnectTimeout));
  timer.async_wait([&](const boost::system::error_code& e) {
    if (!e && !done) {
      boost::system::error_code ignored;
      mSocket.close(ignored);
    }
  });
  mIo.restart();
  mIo.run();
  if (connect_error) {
    error = connect_error == asio::error::operation_aborted ? std::string("connect timed out") : connect_error.message();
    close_stream();
    return false;
  }
  return true;
}

void TcpSource::close_stream() noexcept {
  boost::system::error_code ec;
  mSocket.shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  mSocket.close(ec);
}

void TcpSource::cancel_stream() noexcept {
  boost::system::error_code ec;
  mSocket.cancel(ec);
}

void TcpSource::async_read_some(std::array<char, 65536>& buffer, ReadHandler handler) {
  mSocket.async_read_some(boost::asio::buffer(buffer), std::move(handler));
}

}  // namespace rigtwin::daq
