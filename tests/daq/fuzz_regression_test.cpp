// Regression tests for what the libFuzzer harnesses (fuzz/, scripts/run-fuzz.sh) found: each
// input made the parsers compute with ticks beyond 64 bits (signed overflow, undefined
// behaviour that UBSan reports). The inputs are also in fuzz/corpus/. Each test fails on the
// old code under the asan preset (UBSan) and, without sanitizers, on the asserted outcome.
#include <gtest/gtest.h>

#include "rigtwin/daq/fixed_width.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/timing_monitor.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

ReadBatch feed_c_strings(LogLineParser& p, std::initializer_list<const char*> lines) {
  ReadBatch out;
  for (const char* l : lines) p.feed(l, out);
  p.finish(out);
  return out;
}

// fuzz/corpus/fuzz_log_line/regression-tick-difference-overflow.csv: two times of ±8.9e12 s
// were each within the old ±9e18-tick limit, but their difference was not.
TEST(FuzzRegression, TimesWhoseDifferenceOverflowsAreRejectedNotComputed) {
  LogLineParser p("fuzz.csv");
  const auto out = feed_c_strings(p, {"time_s,top.x_mm", "8.9e12,1", "-8.9e12,2", "0,3", "0.001,4"});
  ASSERT_EQ(out.errors.size(), 2u);
  EXPECT_EQ(out.errors[0].line_number, 2);
  EXPECT_NE(out.errors[0].reason.find("time_s: out of range"), std::string::npos) << out.errors[0].reason;
  EXPECT_EQ(out.errors[1].line_number, 3);
  ASSERT_EQ(out.samples.rows(), 2u);
  EXPECT_EQ(out.samples.ticks[1], 1000);
}

// fuzz/corpus/fuzz_log_line/regression-nominal-interval-overflow.csv: sample_rate_hz 2e-13
// gave a nominal interval of 5e18 ticks, and 3x that overflowed.
TEST(FuzzRegression, ASampleRateBeyondTheTickRangeIsABadHeader) {
  LogLineParser p("fuzz.csv");
  ReadBatch out;
  try {
    p.feed("# sample_rate_hz: 2e-13", out);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "fuzz.csv:1");
    EXPECT_NE(std::string(e.what()).find("sample_rate_hz must lie between"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p.feed("# sample_rate_hz: 3e6", out), InputError);  // above one sample per 1 µs tick
  LogLineParser ok("fuzz.csv");
  EXPECT_NO_THROW(ok.feed("# sample_rate_hz: 5000", out));
}

// fuzz/corpus/fuzz_fixed_width/regression-counter-overflow.txt: a sample counter of 1e300
// overflowed llround and then the interval arithmetic.
TEST(FuzzRegression, ASampleCounterBeyondTheTickRangeIsABadLine) {
  FixedWidthParser p(parse_fixed_width_spec("fields=top.x:1;counter=0;sep=space;rate_hz=2000", "fuzz"));
  ReadBatch out;
  for (const char* l : {"1e300 0.5", "2 0.6", "-1e300 0.7", "5 0.1"}) p.feed(l, out);
  p.finish(out);
  ASSERT_EQ(out.errors.size(), 2u);
  EXPECT_NE(out.errors[0].reason.find("sample counter out of range"), std::string::npos) << out.errors[0].reason;
  ASSERT_EQ(out.samples.rows(), 2u);
  EXPECT_EQ(out.samples.ticks[0], 1000);  // sample 2 at 2 kHz
  EXPECT_EQ(out.samples.ticks[1], 2500);
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.x:1;rate_hz=1e-300", "fuzz"), InputError);
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.x:1;rate_hz=1e7", "fuzz"), InputError);
}

TEST(FuzzRegression, TheTimingMonitorItselfRefusesTicksBeyondItsRange) {
  TimingMonitor m(1e-6, kMaxAbsTick * 2);  // an absurd nominal interval is treated as unknown
  std::vector<StreamEvent> events;
  EXPECT_TRUE(m.observe(0, events));
  EXPECT_FALSE(m.observe(kMaxAbsTick + 1, events));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].detail.find("out of range"), std::string::npos);
  EXPECT_TRUE(m.observe(kMaxAbsTick, events));
}

}  // namespace
}  // namespace rigtwin::daq
