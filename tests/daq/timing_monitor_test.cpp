// Gap, rate-change and out-of-order detection on integer ticks.
#include <gtest/gtest.h>

#include "rigtwin/daq/timing_monitor.hpp"

namespace rigtwin::daq {
namespace {

std::vector<StreamEvent> run(TimingMonitor& m, const std::vector<std::int64_t>& ticks) {
  std::vector<StreamEvent> events;
  for (auto t : ticks) m.observe(t, events);
  m.flush(events);
  return events;
}

std::vector<std::int64_t> uniform(std::int64_t from, std::int64_t step, int n) {
  std::vector<std::int64_t> v;
  for (int i = 0; i < n; ++i) v.push_back(from + step * i);
  return v;
}

TEST(TimingMonitor, SteadyStreamWithJitterHasNoEvents) {
  TimingMonitor m;
  std::vector<std::int64_t> ticks;
  for (int i = 0; i < 200; ++i) ticks.push_back(i * 1000 + (i % 3) * 50);  // ±5 % jitter
  EXPECT_TRUE(run(m, ticks).empty());
  EXPECT_NEAR(static_cast<double>(*m.nominal_interval_ticks()), 1000.0, 60.0);
}

TEST(TimingMonitor, MissingSamplesAreOneGap) {
  TimingMonitor m;
  auto ticks = uniform(0, 200, 50);                   // 5 kHz
  auto after = uniform(ticks.back() + 2000, 200, 50);  // 9 samples missing
  ticks.insert(ticks.end(), after.begin(), after.end());
  const auto events = run(m, ticks);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::gap);
  EXPECT_EQ(events[0].tick, 49 * 200);
  EXPECT_NE(events[0].detail.find("about 9 missing"), std::string::npos) << events[0].detail;
}

TEST(TimingMonitor, TenfoldFasterRateIsARateChange) {
  TimingMonitor m;
  auto ticks = uniform(0, 1000, 50);                  // 1 kHz
  auto after = uniform(ticks.back() + 100, 100, 200);  // 10 kHz
  ticks.insert(ticks.end(), after.begin(), after.end());
  const auto events = run(m, ticks);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::rate_change);
  EXPECT_EQ(events[0].tick, 49000);
  EXPECT_NE(events[0].detail.find("from 1000 Hz to 10000 Hz"), std::string::npos) << events[0].detail;
  EXPECT_EQ(m.nominal_interval_ticks(), 100);
}

TEST(TimingMonitor, TenfoldSlowerRateIsARateChangeNotAGap) {
  TimingMonitor m;
  auto ticks = uniform(0, 100, 50);
  auto after = uniform(ticks.back() + 1000, 1000, 20);
  ticks.insert(ticks.end(), after.begin(), after.end());
  const auto events = run(m, ticks);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::rate_change);
  EXPECT_NE(events[0].detail.find("to 1000 Hz"), std::string::npos) << events[0].detail;
}

TEST(TimingMonitor, KnownRateFromMetadataCatchesAnEarlyGap) {
  TimingMonitor m(1e-6, 200);
  const auto events = run(m, {0, 200, 1000, 1200, 1400, 1600});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::gap);
  EXPECT_EQ(events[0].tick, 200);
}

TEST(TimingMonitor, BackwardsAndRepeatedTimeAreOutOfOrder) {
  TimingMonitor m;
  std::vector<StreamEvent> events;
  EXPECT_TRUE(m.observe(100, events));
  EXPECT_TRUE(m.observe(200, events));
  EXPECT_FALSE(m.observe(150, events));
  EXPECT_FALSE(m.observe(200, events));
  EXPECT_TRUE(m.observe(300, events));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, EventKind::out_of_order);
  EXPECT_EQ(events[1].kind, EventKind::out_of_order);
  EXPECT_EQ(m.last_tick(), 300);
}

TEST(TimingMonitor, LongIntervalAcrossAReconnectIsAGap) {
  TimingMonitor m;
  std::vector<StreamEvent> events;
  for (auto t : uniform(0, 100, 10)) m.observe(t, events);
  m.note_discontinuity();
  m.observe(5000, events);
  m.observe(5100, events);
  m.flush(events);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::gap);
  EXPECT_EQ(events[0].tick, 900);
}

}  // namespace
}  // namespace rigtwin::daq
