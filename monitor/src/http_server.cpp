// The monitor's read-only HTTP server (see http_server.hpp): Boost.Beast sessions on one Asio
// thread. Every connection is a Session: it reads one request at a time (header limit, no body,
// io_timeout), answers it, and either reads the next (keep-alive) or, for /api/events, turns
// into an event stream fed by the server's ticker. All session state lives on the io thread.
#include "rigtwin/monitor/http_server.hpp"

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <atomic>
#include <deque>
#include <optional>
#include <random>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

namespace rigtwin::monitor {
// Named, not anonymous: Server::Impl (declared in the header) holds a Shared.
namespace server_detail {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct Counters {
  std::atomic<std::uint64_t> connections{0}, requests{0}, rejected{0}, events{0}, dropped{0}, open{0};
};

/// Equal strings in time that depends only on their lengths (no early exit on the first byte
/// that differs, so a remote caller cannot find the token byte by byte).
bool same_secret(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0U : 1U;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto y = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0U;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// The value of `name` in a query string (percent-decoded, '+' as space); nullopt if absent or
/// badly encoded.
std::optional<std::string> query_value(std::string_view query, std::string_view name) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) != name) continue;
    const std::string_view raw = eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
    std::string out;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] == '%') {
        if (i + 2 >= raw.size()) return std::nullopt;
        const int hi = hex_value(raw[i + 1]), lo = hex_value(raw[i + 2]);
        if (hi < 0 || lo < 0) return std::nullopt;
        out.push_back(static_cast<char>(hi * 16 + lo));
        i += 2;
      } else {
        out.push_back(raw[i] == '+' ? ' ' : raw[i]);
      }
    }
    return out;
  }
  return std::nullopt;
}

/// One SSE message: every line of the payload its own `data:` line (the client joins them).
std::string sse_message(const std::string& payload) {
  std::string out = "data: ";
  for (const char c : payload) {
    if (c == '\n') {
      out += "\ndata: ";
    } else if (c != '\r') {
      out.push_back(c);
    }
  }
  out += "\n\n";
  return out;
}

class Session;

/// What the sessions share with the server: options, content, counters and the stream list.
struct Shared {
  ServerOptions options;
  ServerContent content;
  Counters counters;
  std::vector<std::weak_ptr<Session>> sessions;  // io thread only
  // Strong: an event-stream session has no operation pending between events, so nothing else
  // keeps it alive. Closed ones are removed at the next tick.
  std::vector<std::shared_ptr<Session>> streams;  // io thread only
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, Shared& shared, bool busy) : mStream(std::move(socket)), mShared(shared), mBusy(busy) {
    ++mShared.counters.open;
  }
  ~Session() { --mShared.counters.open; }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void start() { read_request(); }

  /// Queues one event (io thread). A client too far behind is dropped, not buffered.
  void push(const std::shared_ptr<const std::string>& event) {
    if (!mStreaming || mClosed) return;
    if (mQueue.size() >= mShared.options.max_pending_events) {
      ++mShared.counters.dropped;
      close();
      return;
    }
    mQueue.push_back(event);
    if (mQueue.size() == 1) write_next_event();
  }

  [[nodiscard]] bool closed() const { return mClosed; }

  void close() {
    if (mClosed) return;
    mClosed = true;
    beast::error_code ignored;
    mStream.socket().shutdown(tcp::socket::shutdown_both, ignored);
    mStream.close();
  }

 private:
  void read_request() {
    mParser.emplace();
    mParser->header_limit(static_cast<std::uint32_t>(mShared.options.header_limit_bytes));
    mParser->body_limit(0);
    mStream.expires_after(mShared.options.io_timeout);
    http::async_read(mStream, mBuffer, *mParser,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (mClosed) return;
    if (ec == http::error::end_of_stream || ec == net::error::eof || ec == net::error::connection_reset) {
      close();
      return;
    }
    if (ec == beast::error::timeout) {  // the stream has closed the socket (a slow or silent client)
      mClosed = true;
      ++mShared.counters.rejected;
      return;
    }
    if (ec == http::error::header_limit) {
      reply_error(http::status::request_header_fields_too_large, "request header too large");
      return;
    }
    if (ec == http::error::body_limit || ec == http::error::unexpected_body) {
      reply_error(http::status::payload_too_large, "requests carry no body here");
      return;
    }
    if (ec) {
      reply_error(http::status::bad_request, "malformed request");
      return;
    }
    ++mShared.counters.requests;
    handle(mParser->release());
  }

  void handle(const http::request<http::empty_body>& req) {
    if (mBusy) {
      reply_error(http::status::service_unavailable, "too many clients");
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      reply_error(http::status::method_not_allowed, "read-only: GET and HEAD only", "GET, HEAD");
      return;
    }
    const std::string_view target(req.target().data(), req.target().size());
    if (target.empty() || target.front() != '/') {
      reply_error(http::status::bad_request, "the target must be a path");
      return;
    }
    const std::size_t q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const std::string_view query = q == std::string_view::npos ? std::string_view{} : target.substr(q + 1);
    if (!authorised(req, query)) {
      reply_error(http::status::unauthorized, "a token is needed: open the URL rigtwin printed");
      return;
    }
    const bool head = req.method() == http::verb::head;
    if (path == "/" || path == "/index.html") {
      reply(http::status::ok, "text/html; charset=utf-8", mShared.content.page_html, head, req.keep_alive());
    } else if (path == "/api/status") {
      const std::string body = mShared.content.status_json ? mShared.content.status_json() : std::string("{}");
      reply(http::status::ok, "application/json", body, head, req.keep_alive());
    } else if (path == "/api/events") {
      start_stream(head);
    } else {
      reply_error(http::status::not_found, "no such page: / , /api/status and /api/events are served");
    }
  }

  [[nodiscard]] bool authorised(const http::request<http::empty_body>& req, std::string_view query) const {
    const std::string& token = mShared.options.token;
    if (token.empty()) return true;
    if (const auto v = query_value(query, "token"); v && same_secret(*v, token)) return true;
    const auto auth = req.find(http::field::authorization);
    if (auth == req.end()) return false;
    const std::string_view value(auth->value().data(), auth->value().size());
    constexpr std::string_view cBearer = "Bearer ";
    return value.size() > cBearer.size() && value.substr(0, cBearer.size()) == cBearer &&
           same_secret(value.substr(cBearer.size()), token);
  }

  void reply(http::status status, const char* type, std::string body, bool head, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "rigtwin-monitor");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    // The page's script and styles are inline (served with no network); nothing else may load.
    res->set("Content-Security-Policy", "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'");
    const std::size_t length = body.size();
    if (!head) res->body() = std::move(body);
    res->content_length(length);
    res->keep_alive(keep_alive);
    mStream.expires_after(mShared.options.io_timeout);
    http::async_write(mStream, *res, [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
      if (ec || !keep_alive) {
        self->close();
        return;
      }
      self->read_request();
    });
  }

  void reply_error(http::status status, const char* why, const char* allow = nullptr) {
    ++mShared.counters.rejected;
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "rigtwin-monitor");
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->set(http::field::cache_control, "no-store");
    if (allow != nullptr) res->set(http::field::allow, allow);
    if (status == http::status::unauthorized) res->set(http::field::www_authenticate, "Bearer");
    res->body() = std::string(why) + "\n";
    res->prepare_payload();
    res->keep_alive(false);
    mStream.expires_after(mShared.options.io_timeout);
    http::async_write(mStream, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) { self->close(); });
  }

  void start_stream(bool head) {
    mStreaming = !head;
    beast::error_code ignored;
    mStream.socket().set_option(net::socket_base::send_buffer_size(mShared.options.stream_send_buffer_bytes), ignored);
    auto header = std::make_shared<const std::string>(
        "HTTP/1.1 200 OK\r\nServer: rigtwin-monitor\r\nContent-Type: text/event-stream\r\n"
        "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: keep-alive\r\n\r\n");
    if (head) {
      mStream.expires_after(mShared.options.io_timeout);
      net::async_write(mStream, net::buffer(*header),
                       [self = shared_from_this(), header](beast::error_code, std::size_t) { self->close(); });
      return;
    }
    mShared.streams.push_back(shared_from_this());
    mQueue.push_back(header);
    // The first status at once, so a new page draws without waiting for the next tick.
    const std::string body = mShared.content.status_json ? mShared.content.status_json() : std::string("{}");
    mQueue.push_back(std::make_shared<const std::string>(sse_message(body)));
    write_next_event();
  }

  void write_next_event() {
    if (mQueue.empty() || mClosed) return;
    mStream.expires_after(mShared.options.io_timeout);
    net::async_write(mStream, net::buffer(*mQueue.front()),
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_event_written(ec); });
  }

  void on_event_written(beast::error_code ec) {
    if (mClosed) return;
    if (ec) {
      if (ec == beast::error::timeout) {
        ++mShared.counters.dropped;
        mClosed = true;  // the stream closed the socket
      } else {
        close();
      }
      return;
    }
    ++mShared.counters.events;
    mQueue.pop_front();
    write_next_event();
  }

  beast::tcp_stream mStream;
  beast::flat_buffer mBuffer;
  std::optional<http::request_parser<http::empty_body>> mParser;
  Shared& mShared;
  bool mBusy = false, mStreaming = false, mClosed = false;
  std::deque<std::shared_ptr<const std::string>> mQueue;
};

/// Drops expired entries (sessions that ended) from a weak list.
void prune(std::vector<std::weak_ptr<Session>>& list) {
  std::erase_if(list, [](const std::weak_ptr<Session>& w) { return w.expired(); });
}

}  // namespace server_detail

using namespace server_detail;

bool is_loopback_address(const std::string& address) {
  beast::error_code ec;
  const net::ip::address a = net::ip::make_address(address, ec);
  if (ec) throw ServeError("'" + address + "' is not an IP address (give e.g. 127.0.0.1 or ::1)");
  return a.is_loopback();
}

ServeAddress parse_serve_address(const std::string& text) {
  const auto fail = [&](const std::string& why) {
    return ServeError("'" + text + "': " + why + " (expected PORT, ADDR:PORT or [IPv6]:PORT, e.g. 8080 or 127.0.0.1:8080)");
  };
  ServeAddress out;
  std::string port_text = text;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') throw fail("bad [IPv6]:PORT");
    out.address = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else if (const std::size_t colon = text.rfind(':'); colon != std::string::npos) {
    if (text.find(':') != colon) throw fail("an IPv6 address needs brackets");
    out.address = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos || std::stoul(port_text) > 65535) {
    throw fail("the port must be a number from 0 to 65535");
  }
  out.port = static_cast<std::uint16_t>(std::stoul(port_text));
  (void)is_loopback_address(out.address);  // throws for a name or a malformed address
  return out;
}

void check_token(const std::string& token) {
  if (token.size() < 16 || token.size() > 256 ||
      token.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._~-") != std::string::npos) {
    throw ServeError("a token must be 16 to 256 characters of A-Z a-z 0-9 . _ ~ - (it travels in the page's URL); "
                     "give --token alone for a random one");
  }
}

std::string random_token() {
  std::random_device rd;
  std::string out;
  constexpr const char* cHex = "0123456789abcdef";
  for (int i = 0; i < 8; ++i) {
    const auto v = static_cast<std::uint32_t>(rd());
    for (int b = 0; b < 4; ++b) {
      const auto byte = (v >> (8 * b)) & 0xFFU;
      out.push_back(cHex[byte >> 4U]);
      out.push_back(cHex[byte & 0xFU]);
    }
  }
  return out.substr(0, 32);
}

struct Server::Impl {
  Shared shared;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer ticker{ioc};
  std::thread thread;
  std::uint16_t port = 0;
  std::atomic<bool> stopped{false};
  bool stopping = false;  // io thread only: no handler re-arms once set

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (stopping) return;  // a connection accepted just before the close: dropped with the socket
      if (ec) {
        if (ec != net::error::operation_aborted && acceptor.is_open()) accept();
        return;
      }
      ++shared.counters.connections;
      prune(shared.sessions);
      const bool busy = shared.sessions.size() >= shared.options.max_clients;
      auto session = std::make_shared<Session>(std::move(socket), shared, busy);
      shared.sessions.push_back(session);
      session->start();
      accept();
    });
  }

  void tick() {
    ticker.expires_after(shared.options.push_interval);
    ticker.async_wait([this](beast::error_code ec) {
      // A wait that completed just before cancel() still arrives with success: stopping ends it.
      if (ec || stopping) return;
      std::erase_if(shared.streams, [](const std::shared_ptr<Session>& s) { return s->closed(); });
      if (!shared.streams.empty()) {
        const std::string body = shared.content.status_json ? shared.content.status_json() : std::string("{}");
        const auto event = std::make_shared<const std::string>(sse_message(body));
        for (const auto& s : shared.streams) s->push(event);
      }
      tick();
    });
  }
};

Server::Server(ServerOptions options, ServerContent content) : mImpl(std::make_unique<Impl>()) {
  const std::string where = options.address + ":" + std::to_string(options.port);
  if (!is_loopback_address(options.address) && options.token.empty()) {
    throw ServeError("serving on " + options.address + " (not loopback) needs a token (--token)");
  }
  if (options.max_clients < 1 || options.max_pending_events < 1 || options.push_interval.count() <= 0 ||
      options.io_timeout.count() <= 0 || options.header_limit_bytes < 256) {
    throw ServeError("bad server options for " + where);
  }
  mImpl->shared.options = std::move(options);
  mImpl->shared.content = std::move(content);
  const ServerOptions& o = mImpl->shared.options;
  try {
    const tcp::endpoint endpoint(net::ip::make_address(o.address), o.port);
    mImpl->acceptor.open(endpoint.protocol());
    mImpl->acceptor.set_option(net::socket_base::reuse_address(true));
    mImpl->acceptor.bind(endpoint);
    mImpl->acceptor.listen(net::socket_base::max_listen_connections);
    mImpl->port = mImpl->acceptor.local_endpoint().port();
  } catch (const boost::system::system_error& e) {
    throw ServeError("cannot listen on " + where + ": " + e.code().message());
  }
  mImpl->accept();
  mImpl->tick();
  mImpl->thread = std::thread([impl = mImpl.get()] { impl->ioc.run(); });
}

Server::~Server() { stop(); }

void Server::stop() {
  if (mImpl->stopped.exchange(true)) return;
  net::post(mImpl->ioc, [impl = mImpl.get()] {
    impl->stopping = true;
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    impl->ticker.cancel();
    for (const auto& w : impl->shared.sessions) {
      if (auto s = w.lock()) s->close();
    }
    impl->shared.streams.clear();
    // Whatever completion was already queued (an accept, a write, a tick) is not waited for: run()
    // returns now, and those handlers, with the sessions they hold, go with the io_context.
    impl->ioc.stop();
  });
  if (mImpl->thread.joinable()) mImpl->thread.join();
}

std::uint16_t Server::port() const { return mImpl->port; }

std::string Server::url() const {
  const ServerOptions& o = mImpl->shared.options;
  const bool v6 = o.address.find(':') != std::string::npos;
  std::string u = "http://" + (v6 ? "[" + o.address + "]" : o.address) + ":" + std::to_string(mImpl->port) + "/";
  if (!o.token.empty()) u += "?token=" + o.token;
  return u;
}

ServerStats Server::stats() const {
  const Counters& c = mImpl->shared.counters;
  return {c.connections.load(), c.requests.load(), c.rejected.load(), c.events.load(), c.dropped.load(), c.open.load()};
}

}  // namespace rigtwin::monitor
