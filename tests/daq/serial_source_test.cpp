// serial: over a real pseudo-terminal pair (posix_openpt). The test writes lines to the master,
// the source reads the slave through Boost.Asio's serial_port; then the master is closed
// mid-stream ("the device vanished") and a new pty appears under the same name, as a USB
// adapter re-enumerating would.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "rigtwin/daq/serial_source.hpp"
#include "rigtwin/model/error.hpp"
#include "source_test_util.hpp"

namespace rigtwin::daq {
namespace {

using test::Collected;
using test::read_until;
using namespace std::chrono_literals;

/// A pty pair: the master fd, the slave path.
struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) throw std::runtime_error("no pty");
    slave = ::ptsname(master);
  }
  ~Pty() { close(); }
  void close() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  void write(const std::string& s) const {
    std::size_t off = 0;
    while (off < s.size()) {
      const auto n = ::write(master, s.data() + off, s.size() - off);
      if (n <= 0) throw std::runtime_error("pty write failed");
      off += static_cast<std::size_t>(n);
    }
  }
};

/// A symlink the source opens, re-pointed at a new pty to simulate the device coming back.
struct DeviceLink {
  std::filesystem::path dir, link;
  DeviceLink() {
    char tpl[] = "/tmp/rigtwin-pty-XXXXXX";
    dir = ::mkdtemp(tpl);
    link = dir / "ttyRIG0";
  }
  ~DeviceLink() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  void point_at(const std::string& target) const {
    const auto tmp = dir / "new";
    std::filesystem::remove(tmp);
    std::filesystem::create_symlink(target, tmp);
    std::filesystem::rename(tmp, link);  // atomic replace
  }
};

std::string rows(int from, int to, double t0_s = 0.0) {
  std::string s;
  for (int i = from; i < to; ++i) {
    s += fmt::format("{:.6f},{:.6f},{:.6f}\n", t0_s + i * 0.001, 0.5 * std::sin(0.1 * i), -0.01 * i);
  }
  return s;
}

TEST(SerialSource, ReadsCsvLinesFromAPseudoTerminal) {
  Pty pty;
  SerialSource src(parse_source_uri("serial:" + pty.slave + "?baud=115200&parity=none"));
  src.start();
  ASSERT_TRUE(src.connected());
  pty.write("# sensor: pty-test\ntime_s,top.x_mm,top.z_mm\n" + rows(0, 100));
  pty.write("0.100000,0.1\n0.101000,0.2,abc\n" + rows(102, 150));  // truncated, garbled
  Collected c;
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.samples.rows() >= 148; }));
  EXPECT_EQ(c.samples.rows(), 148u);
  ASSERT_EQ(c.errors.size(), 2u);
  EXPECT_EQ(c.errors[0].line_number, 103);  // 2 header lines + 100 rows, then this one
  EXPECT_NE(c.errors[0].reason.find("truncated"), std::string::npos);
  EXPECT_EQ(c.errors[1].raw, "0.101000,0.2,abc");
  EXPECT_EQ(c.samples.ticks[99], 99000);
  EXPECT_NEAR(c.samples.value_m(10, 0), 0.5e-3 * std::sin(1.0), 1e-9);
  EXPECT_EQ(src.metadata().get("sensor"), "pty-test");
  EXPECT_EQ(c.count(EventKind::gap), 1u);  // the two bad lines left a hole in time
  src.stop();
}

TEST(SerialSource, DeviceVanishesMidStreamAndIsReopened) {
  DeviceLink device;
  auto pty = std::make_unique<Pty>();
  device.point_at(pty->slave);
  SerialSource src(parse_source_uri("serial:" + device.link.string() + "?baud=9600&reopen_ms=20&reopen_max_ms=80"));
  src.start();
  ASSERT_TRUE(src.connected());
  pty->write("time_s,top.x_mm,top.z_mm\n" + rows(0, 50) + "0.050000,0.12");  // the last line cut off
  Collected c;
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.samples.rows() >= 50; }));
  pty->close();  // the device vanishes, and its name with it: a dangling link, as when udev
  // removes the node (pointing at the freed pty would let the source reopen another test's pty
  // that got the same number — a race seen under load)
  device.point_at((device.dir / "gone").string());
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.count(EventKind::reconnect) >= 1; }));
  EXPECT_FALSE(src.connected());
  EXPECT_NE(c.events.back().detail.find("device vanished"), std::string::npos) << c.events.back().detail;
  ASSERT_EQ(c.errors.size(), 1u);
  EXPECT_EQ(c.errors[0].raw, "0.050000,0.12");
  EXPECT_NE(c.errors[0].reason.find("cut off"), std::string::npos);

  // Nothing there for a while: the source keeps retrying without failing.
  c.add(src.read(150ms));
  EXPECT_FALSE(src.connected());

  // The device comes back (a new pty under the same name) and the stream resumes 1 s later.
  pty = std::make_unique<Pty>();
  device.point_at(pty->slave);
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.count(EventKind::reconnect) >= 2; }));
  EXPECT_NE(c.events.back().detail.find("reconnected"), std::string::npos);
  pty->write("time_s,top.x_mm,top.z_mm\n" + rows(1050, 1100));
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.samples.rows() >= 100; }));
  EXPECT_EQ(c.samples.ticks[50], 1050000);
  EXPECT_EQ(c.count(EventKind::gap), 1u);
  EXPECT_EQ(src.reconnects(), 1);
  src.stop();
}

TEST(SerialSource, FixedWidthSensorOverPty) {
  Pty pty;
  SerialSource src(parse_source_uri("serial:" + pty.slave + "?format=fixed&fields=middle.z:1&unit=um&rate_hz=500"));
  src.start();
  pty.write("M0,+0012.5\r\nM0,-0003.0\r\nM0,XXXXXXXX\r\n");
  Collected c;
  ASSERT_TRUE(read_until(src, c, [](const Collected& x) { return x.samples.rows() >= 3; }));
  EXPECT_NEAR(c.samples.value_m(0, 0), 12.5e-6, 1e-15);
  EXPECT_NEAR(c.samples.value_m(1, 0), -3.0e-6, 1e-15);
  EXPECT_TRUE(std::isnan(c.samples.value_m(2, 0)));
  EXPECT_EQ(c.samples.ticks[2], 4000);  // 500 Hz
  EXPECT_EQ(src.channels().size(), 1u);
}

TEST(SerialSource, MissingDeviceIsRetriedNotFatalAndBadOptionsAreErrors) {
  SerialSource src(parse_source_uri("serial:/dev/rigtwin-no-such-tty?reopen_ms=10&reopen_max_ms=40"));
  src.start();
  EXPECT_FALSE(src.connected());
  const auto b = src.read(100ms);
  EXPECT_TRUE(b.empty());
  EXPECT_FALSE(b.finished);
  EXPECT_THROW(SerialSource(parse_source_uri("serial:/dev/x?parity=mark")), InputError);
  EXPECT_THROW(SerialSource(parse_source_uri("serial:/dev/x?baud=fast")), InputError);
  EXPECT_THROW(SerialSource(parse_source_uri("serial:/dev/x?speed=1")), InputError);
  EXPECT_THROW(SerialSource(parse_source_uri("serial:/dev/x?format=fixed")), InputError);  // no fields
  EXPECT_THROW(SerialSource(parse_source_uri("serial:?baud=9600")), InputError);
}

}  // namespace
}  // namespace rigtwin::daq
