// replay: of real files — the bundled example log, a log written by the virtual rig, and logs
// with bad headers and bad lines.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/replay_source.hpp"
#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/model/error.hpp"
#include "source_test_util.hpp"

namespace rigtwin::daq {
namespace {

using test::Collected;
using namespace std::chrono_literals;

struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& text) {
    char tpl[] = "/tmp/rigtwin-replay-XXXXXX";
    const int fd = ::mkstemp(tpl);
    ::close(fd);
    path = tpl;
    std::ofstream(path, std::ios::binary) << text;
  }
  ~TempFile() { std::filesystem::remove(path); }
};

Collected replay_all(const std::string& uri) {
  ReplaySource src(parse_source_uri(uri));
  src.start();
  Collected c;
  for (int i = 0; i < 100000 && !c.finished; ++i) c.add(src.read(100ms));
  return c;
}

TEST(ReplaySource, BundledExampleLogCarriesItsStatedParameters) {
  const std::string file = std::string(RIGTWIN_SOURCE_DIR) + "/examples/logs/virtual-30hz.csv";
  ReplaySource src(parse_source_uri("replay:" + file));
  src.start();
  const auto meta = src.metadata();
  ASSERT_TRUE(meta.get("axis.x.frequency_hz"));
  ASSERT_TRUE(meta.get("sample_rate_hz"));
  EXPECT_EQ(src.channels().size(), 9u);
  Collected c;
  for (int i = 0; i < 10000 && !c.finished; ++i) c.add(src.read(100ms));
  EXPECT_TRUE(c.errors.empty());
  EXPECT_TRUE(c.events.empty());
  const double rate = std::stod(*meta.get("sample_rate_hz"));
  const double duration = std::stod(*meta.get("duration_s"));
  EXPECT_EQ(static_cast<double>(c.samples.rows()), std::floor(rate * duration));
  // Upward zero crossings of top.x in the steady part give the stated frequency (Eq. 2 with slip).
  const double f = std::stod(*meta.get("axis.x.frequency_hz"));
  const double t0 = std::stod(*meta.get("ramp_up_s")) + 0.05;
  const double t1 = duration - std::stod(*meta.get("ramp_down_s")) - 0.05;
  std::vector<double> crossings;
  for (std::size_t r = 1; r < c.samples.rows(); ++r) {
    const double t = c.samples.time_s(r);
    if (t < t0 || t > t1) continue;
    const double a = c.samples.value_m(r - 1, 0), b = c.samples.value_m(r, 0);
    if (a < 0 && b >= 0) crossings.push_back(c.samples.time_s(r - 1) + (t - c.samples.time_s(r - 1)) * (-a) / (b - a));
  }
  ASSERT_GT(crossings.size(), 20u);
  const double f_measured = static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  EXPECT_NEAR(f_measured, f, 0.02 * f);
  // Peak-to-peak of top.x in the steady part against 2A (noise 2 µm, so within 20 µm).
  const double a_mm = std::stod(*meta.get("top.x.amplitude_mm"));
  double lo = 1, hi = -1;
  for (std::size_t r = 0; r < c.samples.rows(); ++r) {
    if (c.samples.time_s(r) < t0 || c.samples.time_s(r) > t1) continue;
    lo = std::min(lo, c.samples.value_m(r, 0));
    hi = std::max(hi, c.samples.value_m(r, 0));
  }
  EXPECT_NEAR((hi - lo) * 1e3, 2 * a_mm, 0.02);
}

TEST(ReplaySource, VirtualRigWrittenAndReplayedIsTheSameStream) {
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri("virtual:?table=middle&dropout_hz=5&duration_s=0.5&seed=5")));
  ReadBatch made;
  while (rig.generate(1000, made)) {
  }
  std::ostringstream os;
  LogWriter w(os, made.samples.channels);
  w.write_metadata(rig.metadata());
  w.write_block(made.samples);
  TempFile file(os.str());
  const auto c = replay_all("replay:" + file.path.string() + "?speed=max&block_rows=333");
  ASSERT_EQ(c.samples.rows(), made.samples.rows());
  EXPECT_EQ(c.samples.ticks, made.samples.ticks);
  for (std::size_t i = 0; i < made.samples.values_m.size(); ++i) {
    const double a = made.samples.values_m[i], b = c.samples.values_m[i];
    if (std::isnan(a)) {
      ASSERT_TRUE(std::isnan(b)) << i;
    } else {
      ASSERT_NEAR(a, b, 1e-13) << i;  // 10 significant digits of mm
    }
  }
  EXPECT_TRUE(c.errors.empty());
}

TEST(ReplaySource, BadLinesAreQuarantinedWithTheirFileLineNumbers) {
  TempFile file("# rig: test\ntime_s,top.z_mm\n0.000,1\n0.001,nan\n0.002\n0.003,1\n0.002,1\n0.004,1\n0.005,1");
  const auto c = replay_all("replay:" + file.path.string());
  EXPECT_EQ(c.samples.rows(), 4u);  // the last line has no newline and still counts
  ASSERT_EQ(c.errors.size(), 3u);
  EXPECT_EQ(c.errors[0].line_number, 4);
  EXPECT_EQ(c.errors[1].line_number, 5);
  EXPECT_EQ(c.errors[2].line_number, 7);
  EXPECT_EQ(c.count(EventKind::out_of_order), 1u);
}

TEST(ReplaySource, HeaderProblemsStopBeforeAnySample) {
  TempFile missing_time("top.x_mm,top.y_mm\n0.1,0.2\n");
  ReplaySource a(parse_source_uri("replay:" + missing_time.path.string()));
  try {
    a.start();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), missing_time.path.string() + ":1");
  }
  TempFile unknown("# x: y\ntime_s,top.x_mm,side.x_mm\n0,1,2\n");
  ReplaySource b(parse_source_uri("replay:" + unknown.path.string()));
  EXPECT_THROW(b.start(), InputError);
  TempFile no_header("0.0,1,2\n");
  ReplaySource c(parse_source_uri("replay:" + no_header.path.string()));
  EXPECT_THROW(c.start(), InputError);
  ReplaySource d(parse_source_uri("replay:/nonexistent/rigtwin.csv"));
  EXPECT_THROW(d.start(), InputError);
  EXPECT_THROW(ReplaySource(parse_source_uri("replay:x.csv?speed=fast")), InputError);
  EXPECT_THROW(ReplaySource(parse_source_uri("replay:x.csv?speed=0")), InputError);
}

TEST(ReplaySource, PacedReplayFollowsTheLogsClock) {
  // 0.4 s of log at speed 2: about 0.2 s of wall time (bounded; pacing only, no speed claim).
  std::string text = "time_s,top.x_mm\n";
  for (int i = 0; i <= 400; ++i) text += std::to_string(i * 0.001) + ",0.1\n";
  TempFile file(text);
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = replay_all("replay:" + file.path.string() + "?speed=2");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(c.samples.rows(), 401u);
  EXPECT_GT(wall, 0.18);
  EXPECT_LT(wall, 3.0);
}

}  // namespace
}  // namespace rigtwin::daq
