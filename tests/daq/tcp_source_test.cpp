// tcp: over loopback. The server is a forked child process on 127.0.0.1 (port 0, then the same
// port again) that streams rows in real time; it is killed with SIGKILL mid-stream and restarted.
// The client must record the loss, reconnect with back-off, note the gap, and receive the rows
// sent after the restart.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "rigtwin/daq/tcp_source.hpp"
#include "rigtwin/model/error.hpp"
#include "source_test_util.hpp"

namespace rigtwin::daq {
namespace {

using test::Collected;
using test::read_until;
using namespace std::chrono_literals;

/// A streaming server in a child process. Binds 127.0.0.1:port (0 = any), reports the port,
/// then for each client: header, then one row per ms from t0_s on, until killed.
class ServerProcess {
 public:
  ServerProcess(std::uint16_t port, double t0_s) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    mPid = ::fork();
    if (mPid == 0) {
      ::close(fds[0]);
      serve(port, t0_s, fds[1]);
      ::_exit(0);
    }
    ::close(fds[1]);
    std::uint16_t bound = 0;
    if (::read(fds[0], &bound, sizeof bound) != static_cast<ssize_t>(sizeof bound)) bound = 0;
    ::close(fds[0]);
    mPort = bound;
  }
  ~ServerProcess() { kill(); }
  void kill() {
    if (mPid > 0) {
      ::kill(mPid, SIGKILL);
      ::waitpid(mPid, nullptr, 0);
      mPid = -1;
    }
  }
  [[nodiscard]] std::uint16_t port() const noexcept { return mPort; }

 private:
  [[noreturn]] static void serve(std::uint16_t port, double t0_s, int report_fd) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    ::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(port);
    std::uint16_t bound = 0;
    if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 && ::listen(s, 4) == 0) {
      socklen_t len = sizeof addr;
      ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
      bound = ntohs(addr.sin_port);
    }
    (void)!::write(report_fd, &bound, sizeof bound);
    ::close(report_fd);
    if (bound == 0) ::_exit(1);
    for (;;) {
      const int c = ::accept(s, nullptr, nullptr);
      if (c < 0) continue;
      std::string head = "# sensor: tcp-test\ntime_s,bottom.x_mm,bottom.y_mm\n";
      (void)!::send(c, head.data(), head.size(), MSG_NOSIGNAL);
      for (long i = 0;; ++i) {
        const std::string row = fmt::format("{:.6f},{:.6f},{:.6f}\n", t0_s + static_cast<double>(i) * 0.001,
                                            0.3 * std::sin(0.2 * static_cast<double>(i)), 0.001 * static_cast<double>(i % 100));
        if (::send(c, row.data(), row.size(), MSG_NOSIGNAL) <= 0) break;
        ::usleep(1000);
      }
      ::close(c);
    }
  }
  pid_t mPid = -1;
  std::uint16_t mPort = 0;
};

TEST(TcpSource, ServerKilledAndRestartedMidStream) {
  auto server = std::make_unique<ServerProcess>(0, 0.0);
  ASSERT_NE(server->port(), 0);
  const std::uint16_t port = server->port();
  TcpSource src(parse_source_uri(fmt::format("tcp:127.0.0.1:{}?backoff_ms=20&backoff_max_ms=100", port)));
  src.start();
  ASSERT_TRUE(src.connected());
  Collected c;
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.samples.rows() >= 100; }));
  const auto before = c.samples.rows();
  EXPECT_EQ(c.samples.ticks.front(), 0);
  EXPECT_EQ(src.metadata().get("sensor"), "tcp-test");

  server->kill();  // SIGKILL mid-stream
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.count(EventKind::reconnect) >= 1; }));
  EXPECT_NE(c.events.back().detail.find("device vanished"), std::string::npos) << c.events.back().detail;
  c.add(src.read(100ms));  // refused connections meanwhile: retried quietly
  EXPECT_FALSE(src.connected());

  server = std::make_unique<ServerProcess>(port, 30.0);  // restarted; its clock is 30 s on
  ASSERT_EQ(server->port(), port);
  ASSERT_TRUE(read_until(src, c, [&](const Collected& x) { return x.samples.rows() >= before + 100; }));
  EXPECT_EQ(c.count(EventKind::reconnect), 2u);
  EXPECT_EQ(c.count(EventKind::gap), 1u);
  // The first row after the restart is t = 30 s, right after the last row before the kill.
  std::size_t first_after = 0;
  while (first_after < c.samples.rows() && c.samples.ticks[first_after] < 30'000'000) ++first_after;
  ASSERT_LT(first_after, c.samples.rows());
  EXPECT_EQ(c.samples.ticks[first_after], 30'000'000);
  for (const auto& e : c.errors) EXPECT_NE(e.reason.find("cut off"), std::string::npos) << e.reason;
  EXPECT_LE(c.errors.size(), 1u);
  EXPECT_EQ(src.reconnects(), 1);
  src.stop();
}

TEST(TcpSource, RefusedConnectionIsRetriedAndBadTargetsAreErrors) {
  // A port nothing listens on: take one from the kernel, then close it.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(s);
  TcpSource src(parse_source_uri(fmt::format("tcp:127.0.0.1:{}?backoff_ms=10", ntohs(addr.sin_port))));
  src.start();
  EXPECT_FALSE(src.connected());
  const auto b = src.read(100ms);
  EXPECT_TRUE(b.empty());
  EXPECT_FALSE(b.finished);
  EXPECT_THROW(TcpSource(parse_source_uri("tcp:localhost")), InputError);
  EXPECT_THROW(TcpSource(parse_source_uri("tcp:127.0.0.1:5020?baud=9600")), InputError);
}

}  // namespace
}  // namespace rigtwin::daq
