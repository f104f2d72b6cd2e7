// Channel kinds beyond displacement (issue 18): names and log columns of every kind round-trip,
// each column is read into its SI unit exactly, and an accelerometer's fit gives the displacement
// of the same motion (daq/acceleration.hpp) — checked against the displacement sensor beside it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "rigtwin/daq/acceleration.hpp"
#include "rigtwin/daq/channel.hpp"
#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/daq/virtual_rig.hpp"

namespace rigtwin::daq {
namespace {

TEST(ChannelKinds, EveryIndexHasOneNameAndOneColumnThatParseBack) {
  std::set<std::string> names, columns;
  for (int i = 0; i < kChannelIndexCount; ++i) {
    const Channel c = channel_from_index(i);
    EXPECT_EQ(c.index(), i);
    EXPECT_EQ(parse_channel(c.name()), c) << c.name();
    EXPECT_EQ(parse_csv_column(c.csv_column()), c) << c.csv_column();
    names.insert(c.name());
    columns.insert(c.csv_column());
  }
  EXPECT_EQ(names.size(), 24u);
  EXPECT_EQ(columns.size(), 24u);
  EXPECT_EQ(channel_from_index(13).csv_column(), "middle.y.accel_m_s2");
  EXPECT_EQ(channel_from_index(20).csv_column(), "bottom.temperature_c");
  EXPECT_EQ(channel_from_index(21).csv_column(), "top.humidity_percent");
  // A kind's column with another kind's unit, or a name without its unit, is no column.
  for (const char* bad : {"top.x_m_s2", "top.x.accel_mm", "top.temperature_percent", "top.humidity_c", "top.x.accel",
                          "top.temperature", "top.x.accel.accel_m_s2", "top.w.accel_m_s2", "left.temperature_c"})
    EXPECT_FALSE(parse_csv_column(bad).has_value()) << bad;
  // The nine displacement channels stay what `all_channels` gives.
  for (const auto& c : all_channels()) EXPECT_EQ(c.quantity, Quantity::displacement);
}

TEST(ChannelKinds, EachColumnIsReadIntoItsSiUnitExactly) {
  LogLineParser p("kinds.csv");
  ReadBatch out;
  for (std::string_view l : {"time_s,top.z_mm,top.z.accel_m_s2,top.temperature_c,top.humidity_percent",
                             "0.000,0.25,-9.81,21.5,45.5", "0.001,,,,"})
    p.feed(l, out);
  p.finish(out);
  ASSERT_TRUE(out.errors.empty()) << out.errors.front().reason;
  ASSERT_EQ(out.samples.rows(), 2u);
  EXPECT_EQ(out.samples.value_m(0, 0), 0.25e-3);   // mm -> m
  EXPECT_EQ(out.samples.value_m(0, 1), -9.81);     // m/s^2 as it is
  EXPECT_EQ(out.samples.value_m(0, 2), 21.5);      // degC as it is
  EXPECT_EQ(out.samples.value_m(0, 3), 0.455);     // percent -> the fraction, correctly rounded
  for (std::size_t c = 0; c < 4; ++c) EXPECT_TRUE(std::isnan(out.samples.value_m(1, c)));
  EXPECT_EQ(p.channels()[1].quantity, Quantity::acceleration);
  // A non-number in a humidity column names that column.
  LogLineParser q("bad.csv");
  ReadBatch bad;
  q.feed("time_s,top.humidity_percent", bad);
  q.feed("0.0,45%", bad);
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_NE(bad.errors[0].reason.find("top.humidity_percent: not a number: '45%'"), std::string::npos)
      << bad.errors[0].reason;
}

TEST(ChannelKinds, AnAccelerometersFitIsTheDisplacementOfTheSameMotion) {
  // The virtual rig's table moving at 0.4 mm, 24 Hz (Eq. 2 at 25 Hz inverter): a displacement
  // sensor and an accelerometer on the same axis, each with its own noise.
  VirtualRigConfig cfg;
  cfg.channels = {{model::Table::top, model::Axis::z}, {model::Table::top, model::Axis::z, Quantity::acceleration}};
  cfg.inverter_frequency_hz = {25, 25, 25};
  cfg.amplitude_m[0][2] = 0.4e-3;
  cfg.phase_rad = {0, 0, -2.0};
  cfg.noise_m = 2e-6;
  cfg.accel_noise_m_s2 = 0.05;
  cfg.sample_rate_hz = 4000;
  cfg.duration_s = 1.5;
  cfg.seed = 11;
  VirtualRig rig(cfg);
  ReadBatch b;
  while (rig.generate(1 << 14, b)) {
  }
  const std::size_t n = b.samples.rows();
  std::vector<double> t(n), x(n), a(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = static_cast<double>(b.samples.ticks[i]) * cfg.tick_resolution_s;
    x[i] = b.samples.value_m(i, 0);
    a[i] = b.samples.value_m(i, 1) + 0.03;  // an accelerometer bias: must not reach A
  }
  const SineFitResult fx = fit_sine_4param(t, x);
  const SineFitResult fa = fit_sine_4param(t, a);
  const SineFitResult from_a = displacement_from_acceleration(fa);
  const double f_true = rig.frequency_hz(model::Axis::z);
  EXPECT_NEAR(fa.amplitude_m, 0.4e-3 * std::pow(2 * model::kPi * f_true, 2), 4.0 * fa.amplitude_u_m);
  EXPECT_NEAR(fa.offset_m, 0.03, 4.0 * fa.offset_u_m);  // the bias went into the offset
  EXPECT_NEAR(from_a.amplitude_m, 0.4e-3, 4.0 * from_a.amplitude_u_m);
  EXPECT_NEAR(from_a.amplitude_m, fx.amplitude_m, 4.0 * std::hypot(from_a.amplitude_u_m, fx.amplitude_u_m));
  EXPECT_NEAR(std::remainder(from_a.phase_rad - fx.phase_rad, 2 * model::kPi), 0.0,
              4.0 * std::hypot(from_a.phase_u_rad, fx.phase_u_rad));
  EXPECT_EQ(from_a.offset_m, 0.0);
  // u(A) holds the frequency's part: 2 A_a u_w / w^3 on top of u(A_a) / w^2.
  const double w = 2 * model::kPi * fa.frequency_hz;
  EXPECT_GE(from_a.amplitude_u_m, fa.amplitude_u_m / (w * w));
  EXPECT_NEAR(from_a.amplitude_u_m,
              std::hypot(fa.amplitude_u_m / (w * w), 2 * fa.amplitude_m * 2 * model::kPi * fa.frequency_u_hz / (w * w * w)),
              1e-18);
}

TEST(ChannelKinds, SummaryOfAChannelSkipsDropouts) {
  const std::vector<double> v = {21.0, NAN, 23.0, 22.0};
  const ChannelSummary s = summarize_channel(v);
  EXPECT_EQ(s.samples, 3u);
  EXPECT_EQ(s.missing, 1u);
  EXPECT_DOUBLE_EQ(s.mean, 22.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_EQ(s.min, 21.0);
  EXPECT_EQ(s.max, 23.0);
}

}  // namespace
}  // namespace rigtwin::daq
