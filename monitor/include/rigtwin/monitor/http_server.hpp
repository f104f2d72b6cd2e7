#pragma once
// rigtwin's one listening socket (issue 17 "Live at the rig"): a small, read-only HTTP/1.1 server
// (Boost.Beast on one Asio thread of its own) for the live monitor's page, its JSON status and
// its Server-Sent Events stream. It is safe by default (docs/reliability.md "The monitor's
// listener"):
//   - it binds 127.0.0.1 unless told otherwise; any address that is not loopback needs a token,
//     then checked on every request (`?token=` or `Authorization: Bearer`), in constant time;
//   - GET and HEAD only, on three routes: nothing it serves can stop, change or delete anything;
//   - a request must arrive whole within io_timeout, its header within header_limit_bytes, with no
//     body; anything else gets a 4xx and the connection closed, never a crash;
//   - at most max_clients connections (the rest get 503); an event-stream client whose writes do
//     not complete within io_timeout, or that falls max_pending_events behind, is dropped: what
//     it has not read is never buffered without bound (its socket's send buffer is kept small).
// The server never touches the recording: it only calls ServerContent::status_json, which the
// caller makes thread-safe and cheap (a snapshot under a mutex).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace rigtwin::monitor {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< an IPv4 or IPv6 literal to bind
  std::uint16_t port = 0;             ///< 0: any free port, the kernel picks (Server::port says which)
  std::string token;                  ///< required on every request when not empty
  std::size_t max_clients = 16;       ///< connections at once; more get 503 Service Unavailable
  std::chrono::milliseconds push_interval{250};  ///< one status event per interval to each stream client
  std::chrono::milliseconds io_timeout{5000};    ///< a request must arrive, a write complete, within this
  std::size_t max_pending_events = 4;            ///< a stream client this many events behind is dropped
  std::size_t header_limit_bytes = 8192;         ///< request line and headers; larger gets 431
  int stream_send_buffer_bytes = 16384;          ///< SO_SNDBUF of event-stream sockets
};

/// What the server serves. Called on the server's thread: status_json must be thread-safe.
struct ServerContent {
  std::string page_html;                     ///< GET /
  std::function<std::string()> status_json;  ///< GET /api/status, and the data of every event
};

/// Counters since start, for tests and the recorder's health line.
struct ServerStats {
  std::uint64_t connections = 0;      ///< accepted
  std::uint64_t requests = 0;         ///< parsed requests
  std::uint64_t rejected = 0;         ///< answered 4xx or 5xx (malformed, unknown, unauthorised, busy)
  std::uint64_t events_sent = 0;      ///< event-stream messages written
  std::uint64_t dropped_slow = 0;     ///< stream clients dropped for not reading
  std::uint64_t clients_now = 0;      ///< open connections
};

/// Binding or configuration failed: the message names the address and port and why.
class ServeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// True for 127.0.0.0/8 and ::1. Throws ServeError for a string that is no IP address.
[[nodiscard]] bool is_loopback_address(const std::string& address);

/// A random 128-bit token in hex (std::random_device), for `--token` when none is given.
[[nodiscard]] std::string random_token();

/// Where `--serve [ADDR:]PORT` says to listen.
struct ServeAddress {
  std::string address = "127.0.0.1";
  std::uint16_t port = 0;
};
/// "8080", "127.0.0.1:8080", "0.0.0.0:8080", "[::1]:8080" (port 0: any free one). Throws
/// ServeError saying what was expected for anything else (a port out of 0..65535, a host name, an
/// IPv6 address without its brackets).
[[nodiscard]] ServeAddress parse_serve_address(const std::string& text);
/// A token given on the command line: 16 to 256 characters of [A-Za-z0-9._~-] (it travels in a
/// URL unescaped). Throws ServeError saying so.
void check_token(const std::string& token);

class Server {
 public:
  /// Binds and starts serving on a thread of its own. Throws ServeError: an address that is not
  /// an IP literal, a non-loopback address without a token, a port in use or not allowed.
  Server(ServerOptions options, ServerContent content);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  /// http://ADDRESS:PORT/ (with ?token=... when there is one): what to open in a browser.
  [[nodiscard]] std::string url() const;
  [[nodiscard]] ServerStats stats() const;
  /// Closes the listener and every connection and joins the thread; idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace rigtwin::monitor
