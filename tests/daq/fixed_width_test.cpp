// Laser-triangulation sensor ASCII lines (Keyence LK-G "M0" answers, Micro-Epsilon optoNCDT
// fixed columns) through the configurable field parser.
#include <gtest/gtest.h>

#include <cmath>

#include "rigtwin/daq/fixed_width.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

TEST(FixedWidthParser, KeyenceStyleFieldsInMillimetres) {
  // LK-G controller reply to M0: "M0,<head A>,<head B>", signed fixed-width mm readings.
  FixedWidthParser p(parse_fixed_width_spec("fields=top.z:1,middle.z:2&unit=mm&rate_hz=1000", "spec"));
  ReadBatch out;
  p.feed("M0,+01.2345,-00.0123\r", out);
  p.feed("M0,+01.2346,-00.0124", out);
  p.feed("M0,+FFFFFFF,-00.0125", out);  // head A out of range: a missing reading
  p.feed("M0,+01.23", out);             // truncated
  p.feed("M0,+01.2?45,-00.0126", out);  // garbled
  p.feed("M0,+01.2347,-00.0127", out);
  ASSERT_EQ(out.samples.rows(), 4u);
  ASSERT_EQ(out.samples.channels.size(), 2u);
  EXPECT_EQ(out.samples.channels[0].name(), "top.z");
  EXPECT_NEAR(out.samples.value_m(0, 0), 1.2345e-3, 1e-15);
  EXPECT_NEAR(out.samples.value_m(0, 1), -0.0123e-3, 1e-15);
  EXPECT_TRUE(std::isnan(out.samples.value_m(2, 0)));
  EXPECT_NEAR(out.samples.value_m(2, 1), -0.0125e-3, 1e-15);
  // Time from the line count at 1 kHz: the two bad lines still took their sample periods.
  EXPECT_EQ(out.samples.ticks[0], 0);
  EXPECT_EQ(out.samples.ticks[1], 1000);
  EXPECT_EQ(out.samples.ticks[3], 5000);
  ASSERT_EQ(out.errors.size(), 2u);
  EXPECT_EQ(out.errors[0].line_number, 4);
  EXPECT_NE(out.errors[0].reason.find("truncated"), std::string::npos);
  EXPECT_EQ(out.errors[1].raw, "M0,+01.2?45,-00.0126");
  EXPECT_NE(out.errors[1].reason.find("not a number"), std::string::npos);
}

TEST(FixedWidthParser, FixedColumnsInMicrometresWithScale) {
  // optoNCDT-style: fixed columns, raw counts of 0.1 µm: "  +012345  -000321".
  FixedWidthParser p(parse_fixed_width_spec("columns=top.x:0-9,top.y:9-18;unit=um;scale=0.1;rate_hz=2000", "spec"));
  ReadBatch out;
  p.feed("  +012345  -000321", out);
  p.feed("  +012346  -000322", out);
  ASSERT_EQ(out.samples.rows(), 2u);
  EXPECT_NEAR(out.samples.value_m(0, 0), 1234.5e-6, 1e-15);
  EXPECT_NEAR(out.samples.value_m(1, 1), -32.2e-6, 1e-15);
  EXPECT_EQ(out.samples.ticks[1], 500);  // 2 kHz
}

TEST(FixedWidthParser, SampleCounterGivesTimeAndRevealsLostLines) {
  FixedWidthParser p(parse_fixed_width_spec("fields=bottom.y:1&sep=space&unit=m&counter=0&rate_hz=100", "spec"));
  ReadBatch out;
  for (int n : {10, 11, 12, 13, 14, 15, 20, 21, 22}) p.feed(std::to_string(n) + "   0.001", out);
  p.finish(out);
  ASSERT_EQ(out.samples.rows(), 9u);
  EXPECT_EQ(out.samples.ticks[0], 100000);  // counter 10 at 100 Hz = 0.1 s
  EXPECT_DOUBLE_EQ(out.samples.value_m(0, 0), 0.001);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, EventKind::gap);
  EXPECT_EQ(out.events[0].tick, 150000);
}

TEST(FixedWidthSpec, BadSpecsNameTheProblem) {
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.z:1", "s"), InputError);                    // no rate
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.q:1&rate_hz=10", "s"), InputError);         // channel
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.z:one&rate_hz=10", "s"), InputError);       // index
  EXPECT_THROW((void)parse_fixed_width_spec("columns=top.z:5-3&rate_hz=10", "s"), InputError);      // range
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.z:1&unit=inch&rate_hz=10", "s"), InputError);
  EXPECT_THROW((void)parse_fixed_width_spec("fields=top.z:1&rate_hz=10&bogus=1", "s"), InputError);
  try {
    (void)parse_fixed_width_spec("fields=top.z:1,top.z:2&rate_hz=10", "serial:/dev/x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigtwin::daq
