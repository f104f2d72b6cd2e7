#pragma once
// A plain POSIX-socket HTTP client for the tests of the monitor's server (tests/monitor) and of
// the commands that serve it (tests/app): every byte on the wire is the test's own, so malformed
// requests can be sent as easily as good ones.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <string>

namespace rigtwin::test {

using namespace std::chrono_literals;

/// A connected loopback client socket, closed on destruction; reads time out after `timeout`.
class Client {
 public:
  explicit Client(std::uint16_t port, std::chrono::milliseconds timeout = std::chrono::milliseconds(3000), int rcvbuf = 0) {
    mFd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(mFd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    timeval tv{};
    tv.tv_sec = static_cast<long>(timeout.count() / 1000);
    tv.tv_usec = static_cast<long>((timeout.count() % 1000) * 1000);
    ::setsockopt(mFd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    mConnected = ::connect(mFd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Client() { ::close(mFd); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  [[nodiscard]] bool connected() const { return mConnected; }
  bool send(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(mFd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  /// Everything until the peer closes or the read times out.
  std::string read_all() {
    std::string out;
    char buf[65536];
    for (;;) {
      const ssize_t n = ::recv(mFd, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  /// Reads until `needle` has appeared `count` times (or timeout / close); returns what was read.
  std::string read_until(const std::string& needle, int count) {
    std::string out;
    char buf[65536];
    while (occurrences(out, needle) < count) {
      const ssize_t n = ::recv(mFd, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  /// True once the peer has closed (recv returns 0) within the read timeout.
  bool closed_by_peer() {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(mFd, buf, sizeof buf, 0);
      if (n == 0) return true;
      if (n < 0) return errno == ECONNRESET;
    }
  }
  static int occurrences(const std::string& s, const std::string& needle) {
    int n = 0;
    for (std::size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + needle.size())) ++n;
    return n;
  }

 private:
  int mFd = -1;
  bool mConnected = false;
};

inline std::string round_trip(std::uint16_t port, const std::string& request) {
  Client c(port);
  EXPECT_TRUE(c.connected());
  c.send(request);
  return c.read_all();
}

inline std::string get(std::uint16_t port, const std::string& target, const std::string& extra = "") {
  return round_trip(port, "GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + extra + "\r\n");
}

inline std::string status_line(const std::string& response) { return response.substr(0, response.find("\r\n")); }

inline std::string body_of(const std::string& response) {
  const std::size_t p = response.find("\r\n\r\n");
  return p == std::string::npos ? std::string() : response.substr(p + 4);
}


/// A listening TCP socket on 127.0.0.1, on a port the kernel picks; close-on-exec, so a rigtwin
/// the test spawns does not inherit it. Closed on destruction (or by close()).
class LoopbackListener {
 public:
  explicit LoopbackListener(int backlog = 1) {
    mFd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (mFd >= 0 && ::bind(mFd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::listen(mFd, backlog) == 0 &&
        ::getsockname(mFd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
      mPort = ntohs(a.sin_port);
    }
  }
  ~LoopbackListener() { close(); }
  LoopbackListener(const LoopbackListener&) = delete;
  LoopbackListener& operator=(const LoopbackListener&) = delete;
  [[nodiscard]] int fd() const { return mFd; }
  [[nodiscard]] std::uint16_t port() const { return mPort; }  ///< 0 if it could not listen
  void close() {
    if (mFd >= 0) ::close(mFd);
    mFd = -1;
  }

 private:
  int mFd = -1;
  std::uint16_t mPort = 0;
};

/// The port of a URL such as "http://127.0.0.1:8080/?token=..." (0 if there is none).
inline std::uint16_t port_of_url(const std::string& url) {
  const std::size_t host = url.find("://");
  if (host == std::string::npos) return 0;
  const std::size_t colon = url.find(':', host + 3);
  if (colon == std::string::npos) return 0;
  return static_cast<std::uint16_t>(std::stoul(url.substr(colon + 1)));
}

}  // namespace rigtwin::test
