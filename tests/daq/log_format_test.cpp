// The CSV log/stream format: header validation, rows, bad lines, and the writer round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

ReadBatch feed_all(LogLineParser& p, std::initializer_list<std::string_view> lines) {
  ReadBatch out;
  for (auto l : lines) p.feed(l, out);
  p.finish(out);
  return out;
}

TEST(LogLineParser, ParsesMetadataHeaderAndRowsInMetres) {
  LogLineParser p("run.csv");
  auto out = feed_all(p, {"# rig: bench-1", "# sample_rate_hz: 1000", "time_s,top.x_mm,bottom.z_mm",
                          "0.000,0.5,-0.25", "0.001,0.4,-0.20\r", "0.002,,-0.1"});
  ASSERT_EQ(p.channels().size(), 2u);
  EXPECT_EQ(p.channels()[1].name(), "bottom.z");
  EXPECT_EQ(p.metadata().get("rig"), "bench-1");
  ASSERT_EQ(out.samples.rows(), 3u);
  EXPECT_TRUE(out.errors.empty());
  EXPECT_EQ(out.samples.ticks[1], 1000);  // 1 ms at 1 µs per tick
  EXPECT_DOUBLE_EQ(out.samples.value_m(0, 0), 0.5e-3);
  EXPECT_DOUBLE_EQ(out.samples.value_m(1, 1), -0.20e-3);
  EXPECT_TRUE(std::isnan(out.samples.value_m(2, 0)));  // empty field = missing reading
}

TEST(LogLineParser, TimeRoundsToTheNearestTick) {
  EXPECT_EQ(LogLineParser::to_ticks(0.0000014, 1e-6), 1);
  EXPECT_EQ(LogLineParser::to_ticks(0.0000016, 1e-6), 2);
  EXPECT_EQ(LogLineParser::to_ticks(3600.000001, 1e-6), 3600000001LL);  // an hour in: still exact
}

TEST(LogLineParser, HeaderWithoutTimeColumnNamesFileLineAndColumn) {
  LogLineParser p("bad.csv");
  ReadBatch out;
  p.feed("# rig: x", out);
  try {
    p.feed("top.x_mm,top.y_mm", out);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "bad.csv:2");
    EXPECT_NE(std::string(e.what()).find("time_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("column 1"), std::string::npos) << e.what();
  }
}

TEST(LogLineParser, UnknownAndDuplicateColumnsAreErrors) {
  {
    LogLineParser p("u.csv");
    ReadBatch out;
    try {
      p.feed("time_s,top.x_mm,top.w_mm", out);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "u.csv:1");
      EXPECT_NE(std::string(e.what()).find("column 3: unknown column 'top.w_mm'"), std::string::npos) << e.what();
    }
  }
  {
    LogLineParser p("d.csv");
    ReadBatch out;
    EXPECT_THROW(p.feed("time_s,top.x_mm,top.x_mm", out), InputError);
  }
  {
    LogLineParser p("m.csv");  // a channel without its unit suffix
    ReadBatch out;
    EXPECT_THROW(p.feed("time_s,top.x", out), InputError);
  }
  {
    LogLineParser p("n.csv");
    ReadBatch out;
    EXPECT_THROW(p.feed("time_s", out), InputError);  // no channels at all
  }
}

TEST(LogLineParser, BadRowsBecomeLineErrorsWithReasonsAndTheStreamGoesOn) {
  LogLineParser p("bad-rows.csv");
  auto out = feed_all(p, {"time_s,top.x_mm,top.y_mm",
                          "0.000,0.1,0.2",
                          "0.001,0.1",            // truncated
                          "0.002,0.1,0.2,0.3",    // too many fields
                          "0.003,0.1,0.2x",       // garbled
                          "0.004,nan,0.2",        // NaN
                          "0.005,0.1,inf",        // inf
                          "0.0@6,0.1,0.2",        // garbled time
                          "0.007,0.1,0.2"});
  ASSERT_EQ(out.samples.rows(), 2u);
  ASSERT_EQ(out.errors.size(), 6u);
  EXPECT_EQ(out.errors[0].line_number, 3);
  EXPECT_EQ(out.errors[0].raw, "0.001,0.1");
  EXPECT_NE(out.errors[0].reason.find("truncated"), std::string::npos);
  EXPECT_NE(out.errors[1].reason.find("expected 3 fields, got 4"), std::string::npos);
  EXPECT_NE(out.errors[2].reason.find("top.y_mm: not a number"), std::string::npos);
  EXPECT_NE(out.errors[3].reason.find("non-finite"), std::string::npos);
  EXPECT_NE(out.errors[4].reason.find("non-finite"), std::string::npos);
  EXPECT_NE(out.errors[5].reason.find("time_s"), std::string::npos);
  EXPECT_EQ(out.errors[5].line_number, 8);
}

TEST(LogLineParser, TimeGoingBackwardsIsAnEventAndTheRowIsQuarantined) {
  LogLineParser p("back.csv");
  auto out = feed_all(p, {"time_s,top.z_mm", "0.000,1", "0.001,1", "0.002,1", "0.0015,1", "0.003,1"});
  EXPECT_EQ(out.samples.rows(), 4u);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, EventKind::out_of_order);
  EXPECT_EQ(out.events[0].tick, 1500);
  ASSERT_EQ(out.errors.size(), 1u);
  EXPECT_EQ(out.errors[0].line_number, 5);
  EXPECT_NE(out.errors[0].reason.find("backwards"), std::string::npos);
}

TEST(LogLineParser, RepeatedHeaderIsAcceptedButAChangedOneIsNot) {
  LogLineParser p("s");
  ReadBatch out;
  p.feed("time_s,top.z_mm", out);
  p.feed("0,1", out);
  p.feed("time_s,top.z_mm", out);  // e.g. resent after a reconnect
  p.feed("0.001,1", out);
  EXPECT_EQ(out.samples.rows(), 2u);
  EXPECT_THROW(p.feed("time_s,top.x_mm", out), InputError);
}

TEST(LogLineParser, RowBeforeHeaderAndOverlongLineAreQuarantined) {
  LogLineParser p("s");
  ReadBatch out;
  p.feed("0.5,1,2", out);
  p.feed("time_s,top.z_mm", out);
  p.feed(std::string(kMaxLineLength + 10, '1'), out);
  ASSERT_EQ(out.errors.size(), 2u);
  EXPECT_NE(out.errors[0].reason.find("before the header"), std::string::npos);
  EXPECT_NE(out.errors[1].reason.find("longer than"), std::string::npos);
}

TEST(LogWriter, WritesTimeExactlyFromTicksAndRoundTrips) {
  EXPECT_EQ(LogWriter::format_time(1234500, 1e-6), "1.234500");
  EXPECT_EQ(LogWriter::format_time(-5, 1e-6), "-0.000005");
  EXPECT_EQ(LogWriter::format_time(7, 1.0), "7");
  std::ostringstream os;
  const std::vector<Channel> channels{{model::Table::top, model::Axis::x}, {model::Table::middle, model::Axis::z}};
  LogWriter w(os, channels);
  LogMetadata m;
  m.set("rig", "test");
  w.write_metadata(m);
  const double row0[] = {0.000123456, -0.5e-3};
  const double row1[] = {std::nan(""), 1e-3};
  w.write_row(0, row0);
  w.write_row(200, row1);
  EXPECT_EQ(os.str(), "# rig: test\ntime_s,top.x_mm,middle.z_mm\n0.000000,0.123456,-0.5\n0.000200,,1\n");

  LogLineParser p("round-trip");
  ReadBatch out;
  std::istringstream in(os.str());
  for (std::string line; std::getline(in, line);) p.feed(line, out);
  ASSERT_EQ(out.samples.rows(), 2u);
  EXPECT_EQ(out.samples.ticks[1], 200);
  EXPECT_NEAR(out.samples.value_m(0, 0), 0.000123456, 1e-15);
  EXPECT_TRUE(std::isnan(out.samples.value_m(1, 0)));
  EXPECT_EQ(p.metadata().get("rig"), "test");
}

TEST(ParseDouble, IsStrict) {
  EXPECT_EQ(parse_double("+01.2345"), 1.2345);
  EXPECT_EQ(parse_double("-0.5"), -0.5);
  EXPECT_FALSE(parse_double("1.2.3"));
  EXPECT_FALSE(parse_double("1e"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("0x10"));
}

}  // namespace
}  // namespace rigtwin::daq
