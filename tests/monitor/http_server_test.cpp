// The monitor's HTTP server (monitor/http_server.hpp) on real loopback sockets, spoken to with
// plain POSIX sockets so that every byte on the wire is the test's: the routes and the event
// stream, read-only methods, the token, and what broken or hostile clients get (RFC 9110 / 9112
// status codes: 400 malformed, 401 no token, 404 unknown, 405 not GET/HEAD, 413 a body, 431
// huge headers, 503 too many clients), a client that never reads, and fuzzed request lines.
#include "rigtwin/monitor/http_server.hpp"
#include "http_client.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace rigtwin::monitor {
namespace {

using test::Client;
using test::body_of;
using test::get;
using test::round_trip;
using test::status_line;

using namespace std::chrono_literals;

/// A server with a counter in its status, fast ticks and short timeouts for the tests.
struct Fixture {
  explicit Fixture(ServerOptions o = fast()) : server(o, {"<!doctype html><title>rig</title>", [this] {
    return "{\"tick\":" + std::to_string(++calls) + "}";
  }}) {}
  static ServerOptions fast() {
    ServerOptions o;
    o.push_interval = 20ms;
    o.io_timeout = 400ms;
    return o;
  }
  std::atomic<int> calls{0};
  Server server;
};

TEST(MonitorServer, ServesThePageTheStatusAndTheEventStream) {
  Fixture f;
  const std::string page = get(f.server.port(), "/");
  EXPECT_EQ(status_line(page), "HTTP/1.1 200 OK");
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos);
  EXPECT_NE(page.find("Cache-Control: no-store"), std::string::npos);
  EXPECT_EQ(body_of(page), "<!doctype html><title>rig</title>");
  const std::string status = get(f.server.port(), "/api/status");
  EXPECT_EQ(status_line(status), "HTTP/1.1 200 OK");
  EXPECT_NE(status.find("Content-Type: application/json"), std::string::npos);
  EXPECT_EQ(body_of(status).rfind("{\"tick\":", 0), 0U) << status;

  Client c(f.server.port());
  c.send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  const std::string events = c.read_until("}\n\n", 3);
  EXPECT_EQ(status_line(events), "HTTP/1.1 200 OK");
  EXPECT_NE(events.find("Content-Type: text/event-stream"), std::string::npos);
  EXPECT_GE(Client::occurrences(events, "data: {\"tick\":"), 3) << events;
  EXPECT_GE(f.server.stats().events_sent, 3U);
  EXPECT_NE(f.server.url().find("http://127.0.0.1:" + std::to_string(f.server.port()) + "/"), std::string::npos);
}

TEST(MonitorServer, IsReadOnlyGetAndHeadOnly) {
  Fixture f;
  for (const char* method : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS"}) {
    const std::string r = round_trip(f.server.port(), std::string(method) + " / HTTP/1.1\r\nHost: x\r\n\r\n");
    EXPECT_EQ(status_line(r), "HTTP/1.1 405 Method Not Allowed") << method;
    EXPECT_NE(r.find("Allow: GET, HEAD"), std::string::npos) << method;
  }
  const std::string head = round_trip(f.server.port(), "HEAD / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(status_line(head), "HTTP/1.1 200 OK");
  EXPECT_NE(head.find("Content-Length: 33"), std::string::npos) << head;
  EXPECT_EQ(body_of(head), "");
}

TEST(MonitorServer, BrokenRequestsGetA4xxAndTheServerServesTheNext) {
  Fixture f;
  const std::uint16_t p = f.server.port();
  EXPECT_EQ(status_line(round_trip(p, "GARBAGE\r\n\r\n")), "HTTP/1.1 400 Bad Request");
  EXPECT_EQ(status_line(round_trip(p, "GET / HTTP/9.9\r\n\r\n")).substr(0, 12), "HTTP/1.1 400");
  EXPECT_EQ(status_line(get(p, "/nothing-here")), "HTTP/1.1 404 Not Found");
  EXPECT_EQ(status_line(get(p, "http://example.com/")), "HTTP/1.1 400 Bad Request");
  // A header far beyond the limit: 431, and the server did not buffer it all.
  const std::string huge = "GET / HTTP/1.1\r\nHost: x\r\nX-Junk: " + std::string(200000, 'a') + "\r\n\r\n";
  EXPECT_EQ(status_line(round_trip(p, huge)), "HTTP/1.1 431 Request Header Fields Too Large");
  // A body, where none is taken.
  EXPECT_EQ(status_line(round_trip(p, "GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello")),
            "HTTP/1.1 413 Payload Too Large");
  EXPECT_EQ(status_line(get(p, "/api/status")), "HTTP/1.1 200 OK");
  EXPECT_GE(f.server.stats().rejected, 6U);
}

TEST(MonitorServer, ASilentClientIsClosedAfterTheTimeout) {
  Fixture f;
  Client c(f.server.port(), 3000ms);
  c.send("GET / HTTP/1.1\r\nHost: x\r\n");  // never finishes its header
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(c.closed_by_peer());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2500ms);
  EXPECT_EQ(status_line(get(f.server.port(), "/api/status")), "HTTP/1.1 200 OK");
}

TEST(MonitorServer, AStreamClientThatNeverReadsIsDroppedAndTheOthersKeepReceiving) {
  // 30 kB per event every 20 ms: the silent client's socket buffers (a few kB each way) fill with
  // the first event, its next write does not complete, and it is dropped after io_timeout. The
  // reader may lag by 50 events (1 s) before it would be dropped: slack for a loaded machine.
  ServerOptions o = Fixture::fast();
  o.push_interval = 20ms;
  o.max_pending_events = 50;
  o.stream_send_buffer_bytes = 4096;
  std::atomic<int> calls{0};
  const std::string big(30000, 'x');
  Server server(o, {"", [&] { return "{\"n\":" + std::to_string(++calls) + ",\"pad\":\"" + big + "\"}"; }});
  Client silent(server.port(), 3000ms, 4096);
  silent.send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  Client reader(server.port(), 3000ms);
  reader.send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  std::string got;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (server.stats().dropped_slow < 1 && std::chrono::steady_clock::now() < deadline) {
    got += reader.read_until("\n\n", 2);
    got.clear();
  }
  EXPECT_GE(server.stats().dropped_slow, 1U);
  // The reader is still served after the silent one was dropped.
  const std::string after = reader.read_until("\n\n", 3);
  EXPECT_GE(Client::occurrences(after, "data: {\"n\":"), 2)
      << "dropped " << server.stats().dropped_slow << ", open " << server.stats().clients_now << ", read "
      << after.size() << " bytes";
  EXPECT_EQ(server.stats().dropped_slow, 1U) << "the reader was dropped too";
}

TEST(MonitorServer, ANonLoopbackAddressNeedsAToken) {
  ServerOptions open = Fixture::fast();
  open.address = "0.0.0.0";
  try {
    Server s(open, {"", nullptr});
    ADD_FAILURE() << "0.0.0.0 without a token was accepted";
  } catch (const ServeError& e) {
    EXPECT_NE(std::string(e.what()).find("needs a token (--token)"), std::string::npos) << e.what();
  }
  ServerOptions guarded = open;
  guarded.token = "s3cret+token";
  Server s(guarded, {"page", nullptr});
  const std::uint16_t p = s.port();
  EXPECT_EQ(status_line(get(p, "/")), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status_line(get(p, "/?token=wrong")), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status_line(get(p, "/api/events?token=s3cret")), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status_line(get(p, "/?token=s3cret%2Btoken")), "HTTP/1.1 200 OK");
  EXPECT_EQ(status_line(get(p, "/api/status", "Authorization: Bearer s3cret+token\r\n")), "HTTP/1.1 200 OK");
  EXPECT_EQ(status_line(get(p, "/api/status", "Authorization: Bearer nope\r\n")), "HTTP/1.1 401 Unauthorized");
  EXPECT_NE(s.url().find("?token=s3cret+token"), std::string::npos);
}

TEST(MonitorServer, APortInUseOrABadAddressIsAClearError) {
  Fixture f;
  ServerOptions again = Fixture::fast();
  again.port = f.server.port();
  try {
    Server s(again, {"", nullptr});
    ADD_FAILURE() << "a second server bound the same port";
  } catch (const ServeError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(again.port)), std::string::npos)
        << e.what();
  }
  ServerOptions named = Fixture::fast();
  named.address = "localhost";
  EXPECT_THROW(Server(named, {"", nullptr}), ServeError);
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_FALSE(is_loopback_address("192.168.1.10"));
  EXPECT_EQ(random_token().size(), 32U);
  EXPECT_NE(random_token(), random_token());
}

TEST(MonitorServer, MoreClientsThanAllowedGet503) {
  ServerOptions o = Fixture::fast();
  o.max_clients = 2;
  o.io_timeout = 3000ms;
  Server s(o, {"page", nullptr});
  Client a(s.port()), b(s.port());
  ASSERT_TRUE(a.connected() && b.connected());
  std::this_thread::sleep_for(100ms);  // both accepted
  EXPECT_EQ(status_line(get(s.port(), "/")), "HTTP/1.1 503 Service Unavailable");
}

TEST(MonitorServer, FuzzedRequestsNeverCrashItNorGetA5xx) {
  Fixture f;
  const std::uint16_t p = f.server.port();
  std::mt19937_64 rng(20261218);
  const std::vector<std::string> methods{"GET", "HEAD", "POST", "G\x01T", "", "GET GET", "get"};
  const std::vector<std::string> pieces{"/", "/api/status", "/api/events", "?", "&", "=", "token=", "%", "%zz",
                                        "%00", "..", "/../../etc/passwd", "\x7f", " ", "\t", "#", "\xff\xfe",
                                        std::string(3000, 'A'), "\r", "\n"};
  int answered = 0;
  for (int i = 0; i < 200; ++i) {
    std::string target;
    const int n = static_cast<int>(rng() % 6);
    for (int k = 0; k < n; ++k) target += pieces[rng() % pieces.size()];
    std::string req = methods[rng() % methods.size()] + " " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n";
    if (rng() % 4 == 0) req += "X-" + std::to_string(rng()) + ": " + pieces[rng() % pieces.size()] + "\r\n";
    req += "\r\n";
    if (rng() % 5 == 0) {  // raw bytes instead
      req.clear();
      for (int k = 0; k < 64; ++k) req.push_back(static_cast<char>(rng() % 256));
    }
    Client c(p, 1000ms);
    c.send(req);
    const std::string r = c.read_until("\r\n\r\n", 1);  // the status and headers are enough
    if (r.empty()) continue;  // closed, e.g. a timed-out stream
    ++answered;
    EXPECT_EQ(r.rfind("HTTP/1.1 ", 0), 0U) << req;
    EXPECT_NE(r.substr(9, 1), "5") << status_line(r) << " for " << req;
  }
  EXPECT_GT(answered, 150);
  EXPECT_EQ(status_line(get(p, "/api/status")), "HTTP/1.1 200 OK");
}

TEST(MonitorServer, StopClosesEveryConnectionAndIsIdempotent) {
  auto f = std::make_unique<Fixture>();
  Client c(f->server.port(), 3000ms);
  c.send("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  (void)c.read_until("\n\n", 1);
  f->server.stop();
  f->server.stop();
  EXPECT_TRUE(c.closed_by_peer());
  f.reset();
}

}  // namespace
}  // namespace rigtwin::monitor

namespace rigtwin::monitor {
namespace {

TEST(MonitorServeAddress, ParsesPortAddressAndBracketedIpv6) {
  EXPECT_EQ(parse_serve_address("8080").address, "127.0.0.1");
  EXPECT_EQ(parse_serve_address("8080").port, 8080);
  EXPECT_EQ(parse_serve_address("0").port, 0);
  EXPECT_EQ(parse_serve_address("0.0.0.0:80").address, "0.0.0.0");
  EXPECT_EQ(parse_serve_address("[::1]:9000").address, "::1");
  EXPECT_EQ(parse_serve_address("[::1]:9000").port, 9000);
  for (const char* bad : {"", "x", "65536", "-1", "127.0.0.1:", "localhost:80", "::1:80", "[::1]80", "[::1]", "1.2.3:80",
                          "127.0.0.1:8o80", "127.0.0.1:123456"}) {
    EXPECT_THROW((void)parse_serve_address(bad), ServeError) << bad;
  }
}

TEST(MonitorServeAddress, TokensAreLongAndUrlSafe) {
  EXPECT_NO_THROW(check_token(random_token()));
  EXPECT_NO_THROW(check_token("lab-PC_7.rig~token"));
  EXPECT_THROW(check_token("short"), ServeError);
  EXPECT_THROW(check_token("has space in the token"), ServeError);
  EXPECT_THROW(check_token("percent%20encoded-token"), ServeError);
  EXPECT_THROW(check_token(std::string(257, 'a')), ServeError);
  EXPECT_NE(random_token(), random_token());
}

}  // namespace
}  // namespace rigtwin::monitor
