// The virtual rig: its known parameters must be visible in its output.
// References: seed paper Eq. 1 (S = A sin(2 pi f t + phi)) and Eq. 2 (n = N_e f / (60 f_e),
// one excitation per revolution), with the slip of model::MotorModel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

ReadBatch generate_all(const std::string& uri) {
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri(uri)));
  ReadBatch out;
  while (rig.generate(1000, out)) {
  }
  return out;
}

std::vector<double> column(const SampleBlock& b, std::size_t c) {
  std::vector<double> v;
  for (std::size_t r = 0; r < b.rows(); ++r) v.push_back(b.value_m(r, c));
  return v;
}

/// Frequency from upward zero crossings, interpolated linearly between samples.
double zero_crossing_frequency_hz(const SampleBlock& b, std::size_t c) {
  std::vector<double> crossings;
  for (std::size_t r = 1; r < b.rows(); ++r) {
    const double a = b.value_m(r - 1, c), v = b.value_m(r, c);
    if (a < 0 && v >= 0) crossings.push_back(b.time_s(r - 1) + (b.time_s(r) - b.time_s(r - 1)) * (-a) / (v - a));
  }
  return static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

TEST(VirtualRig, NoiselessPeakToPeakIsTwiceTheAmplitudeWithinQuantisation) {
  // A = 0.5 mm (x), 0.3 mm (z); 30 Hz at 5 kHz samples a crest to within 1 - cos(pi f / fs).
  const auto out = generate_all("virtual:?table=top&f=30&ax_mm=0.5&ay_mm=0.4&az_mm=0.3&noise_mm=0&resolution_mm=0.0001&rate_hz=5000&duration_s=1");
  ASSERT_EQ(out.samples.rows(), 5000u);
  const double sampling = 1.0 - std::cos(model::kPi * 28.8 / 5000.0);
  for (auto [c, a_mm] : {std::pair{0, 0.5}, {1, 0.4}, {2, 0.3}}) {
    const auto v = column(out.samples, static_cast<std::size_t>(c));
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    EXPECT_NEAR((*hi - *lo) * 1e3, 2 * a_mm, 2 * a_mm * sampling + 1e-4) << "channel " << c;
  }
}

TEST(VirtualRig, ZeroCrossingsGiveTheMotorFrequencyOfEq2WithSlip) {
  // 40 Hz inverter, 2880 r/min at 50 Hz nameplate, extra slip 3 %: f = 0.97 * 2880 * 40 / 3000.
  const double expected_hz = 0.97 * 2880.0 * 40.0 / (60.0 * 50.0);
  const auto out = generate_all("virtual:?channels=middle.y&fy=40&slip=0.03&noise_mm=0&rate_hz=5000&duration_s=2");
  EXPECT_NEAR(zero_crossing_frequency_hz(out.samples, 0), expected_hz, 1e-3);
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri("virtual:?fy=40&slip=0.03")));
  EXPECT_DOUBLE_EQ(rig.frequency_hz(model::Axis::y), expected_hz);
}

TEST(VirtualRig, PhaseAtTimeZeroIsTheGivenPhase) {
  // S(0) = A sin(phi): with phi = pi/6 and A = 0.4 mm the first sample reads 0.2 mm.
  const auto out = generate_all("virtual:?channels=top.x&px_rad=0.5235987755982988&ax_mm=0.4&noise_mm=0&resolution_mm=0&duration_s=0.1");
  EXPECT_NEAR(out.samples.value_m(0, 0), 0.2e-3, 1e-12);
}

TEST(VirtualRig, SecondHarmonicHasTheGivenRelativeAmplitudeAndPhase) {
  // f = 2880 * 25 / 3000 = 24 Hz sampled at 4800 Hz for 1 s: 24 whole periods of 200 samples,
  // so the discrete Fourier projections onto f and 2 f are exact. S = A [sin(w t + phi) +
  // h2 sin(2 (w t + phi) + phi2)]: the 2 f component has amplitude h2 A and phase 2 phi + phi2.
  const double a = 0.5e-3, phi = 0.4, h2 = 0.2, phi2 = 0.9;
  const auto out = generate_all("virtual:?channels=top.z&fz=25&az_mm=0.5&pz_rad=0.4&h2=0.2&h2_phase_rad=0.9"
                                "&noise_mm=0&resolution_mm=0&rate_hz=4800&duration_s=1");
  ASSERT_EQ(out.samples.rows(), 4800u);
  auto component = [&](double f_hz) {  // {amplitude, phase} of S at f_hz
    double s = 0.0, c = 0.0;
    for (std::size_t r = 0; r < out.samples.rows(); ++r) {
      const double w = 2.0 * model::kPi * f_hz * out.samples.time_s(r);
      s += out.samples.value_m(r, 0) * std::sin(w);
      c += out.samples.value_m(r, 0) * std::cos(w);
    }
    const double n = static_cast<double>(out.samples.rows());
    return std::pair{2.0 * std::hypot(s, c) / n, std::atan2(c, s)};
  };
  const auto [a1, p1] = component(24.0);
  const auto [a2, p2] = component(48.0);
  EXPECT_NEAR(a1, a, 1e-12);
  EXPECT_NEAR(p1, phi, 1e-9);
  EXPECT_NEAR(a2, h2 * a, 1e-12);
  EXPECT_NEAR(p2, 2.0 * phi + phi2, 1e-9);
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri("virtual:?h2=0.2&h2_phase_rad=0.9")));
  EXPECT_EQ(rig.metadata().get("h2"), "0.2");
  EXPECT_THROW(VirtualRig(virtual_rig_config_from_uri(parse_source_uri("virtual:?h2=-0.1"))), InputError);
}

TEST(VirtualRig, NoiseHasTheConfiguredSpread) {
  const auto out = generate_all("virtual:?channels=top.z&az_mm=0&noise_mm=0.002&resolution_mm=0&rate_hz=5000&duration_s=2&seed=7");
  const auto v = column(out.samples, 0);
  double s = 0, s2 = 0;
  for (double x : v) s += x, s2 += x * x;
  const double n = static_cast<double>(v.size());
  const double sd = std::sqrt(s2 / n - (s / n) * (s / n));
  EXPECT_NEAR(sd, 2e-6, 2e-6 * 4.0 / std::sqrt(2.0 * n));  // 4 standard errors of an sd estimate
  EXPECT_NEAR(s / n, 0.0, 4.0 * 2e-6 / std::sqrt(n));
}

TEST(VirtualRig, SameSeedSameSamplesWhateverTheBlockSize) {
  const std::string uri = "virtual:?table=bottom&noise_mm=0.01&dropout_hz=20&duration_s=0.5&seed=42";
  VirtualRig a(virtual_rig_config_from_uri(parse_source_uri(uri)));
  VirtualRig b(virtual_rig_config_from_uri(parse_source_uri(uri)));
  ReadBatch x, y;
  while (a.generate(4096, x)) {
  }
  while (b.generate(7, y)) {
  }
  ASSERT_EQ(x.samples.values_m.size(), y.samples.values_m.size());
  for (std::size_t i = 0; i < x.samples.values_m.size(); ++i) {
    const double p = x.samples.values_m[i], q = y.samples.values_m[i];
    ASSERT_TRUE((std::isnan(p) && std::isnan(q)) || p == q) << i;
  }
  EXPECT_EQ(x.events.size(), y.events.size());
  const auto other = generate_all("virtual:?table=bottom&noise_mm=0.01&dropout_hz=20&duration_s=0.5&seed=43");
  EXPECT_NE(other.samples.values_m[1], x.samples.values_m[1]);
}

TEST(VirtualRig, DropoutsAreMissingValuesWithEvents) {
  const auto out = generate_all("virtual:?table=top&dropout_hz=10&dropout_ms=4&rate_hz=5000&duration_s=2&seed=3");
  ASSERT_GT(out.events.size(), 5u);
  ASSERT_LT(out.events.size(), 40u);  // Poisson, mean 20
  std::size_t missing = 0;
  for (double v : out.samples.values_m) missing += std::isnan(v) ? 1 : 0;
  for (const auto& e : out.events) EXPECT_EQ(e.kind, EventKind::dropout);
  EXPECT_GT(missing, 0u);
  EXPECT_LE(missing, out.events.size() * 20);  // 4 ms at 5 kHz = 20 samples each
}

TEST(VirtualRig, RampsGrowAndShrinkTheAmplitudeAndShiftThePhase) {
  // 1 s up, 1 s steady, 1 s down; envelope (f(t)/f)^2.
  const std::string uri = "virtual:?channels=top.x&f=30&ax_mm=1&noise_mm=0&resolution_mm=0&ramp_up_s=1&ramp_down_s=1&duration_s=3&rate_hz=2000";
  const auto out = generate_all(uri);
  auto peak = [&](double t0, double t1) {
    double m = 0;
    for (std::size_t r = 0; r < out.samples.rows(); ++r) {
      if (out.samples.time_s(r) >= t0 && out.samples.time_s(r) < t1) m = std::max(m, std::abs(out.samples.value_m(r, 0)));
    }
    return m;
  };
  EXPECT_LT(peak(0.0, 0.2), 0.05e-3);
  EXPECT_NEAR(peak(1.2, 1.8), 1e-3, 1e-5);
  EXPECT_LT(peak(2.8, 3.0), 0.05e-3);
  // In the steady part S = A sin(2 pi f t + phi_steady) with phi_steady = -pi f T_up.
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri(uri)));
  const double f = rig.frequency_hz(model::Axis::x);
  const double phi = rig.steady_phase_rad(model::Axis::x);
  for (std::size_t r = 2400; r < 2500; ++r) {
    const double t = out.samples.time_s(r);
    ASSERT_NEAR(out.samples.value_m(r, 0), 1e-3 * std::sin(2 * model::kPi * f * t + phi), 1e-9) << t;
  }
}

TEST(VirtualRig, AmplitudeFromTheEccentricCalibration) {
  // Halfway between settings 0 and 100: the mean of the two amplitudes.
  VirtualRig rig(virtual_rig_config_from_uri(
      parse_source_uri("virtual:?eccentric=50&cal_mm=0:0.2:0.2:0.1,100:1.0:0.8:0.5")));
  EXPECT_NEAR(rig.amplitude_m(model::Table::middle, model::Axis::x), 0.6e-3, 1e-15);
  EXPECT_NEAR(rig.amplitude_m(model::Table::top, model::Axis::z), 0.3e-3, 1e-15);
  EXPECT_THROW(VirtualRig(virtual_rig_config_from_uri(parse_source_uri("virtual:?eccentric=150&cal_mm=0:0.2:0.2:0.1,100:1:1:1"))),
               InputError);
}

TEST(VirtualRig, BadOptionsAreInputErrors) {
  EXPECT_THROW((void)virtual_rig_config_from_uri(parse_source_uri("virtual:?fx=abc")), InputError);
  EXPECT_THROW((void)virtual_rig_config_from_uri(parse_source_uri("virtual:?frequency=30")), InputError);
  EXPECT_THROW((void)virtual_rig_config_from_uri(parse_source_uri("virtual:?table=side")), InputError);
  EXPECT_THROW(VirtualRig(virtual_rig_config_from_uri(parse_source_uri("virtual:?rate_hz=-1"))), InputError);
  EXPECT_THROW(VirtualRig(virtual_rig_config_from_uri(parse_source_uri("virtual:?ramp_up_s=2&duration_s=1"))), InputError);
  EXPECT_THROW((void)open_source("virtuel:?fx=30"), InputError);
}

TEST(VirtualRig, MetadataStatesTheKnownParameters) {
  VirtualRig rig(virtual_rig_config_from_uri(parse_source_uri("virtual:?fx=25&ax_mm=0.7&rate_hz=2000")));
  const auto m = rig.metadata();
  EXPECT_EQ(m.get("sample_rate_hz"), "2000");
  EXPECT_EQ(m.get("axis.x.frequency_hz"), "24");  // 2880 * 25 / 3000
  EXPECT_EQ(m.get("top.x.amplitude_mm"), "0.7");
}

TEST(VirtualSource, PacedAtRealTimeTakesAboutTheStreamsDuration) {
  // Bounded: 0.3 s of stream at speed 1. Pacing only, not a speed measurement.
  auto src = open_source("virtual:?table=top&duration_s=0.3&rate_hz=1000&speed=1");
  src->start();
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t rows = 0;
  for (int i = 0; i < 1000; ++i) {
    auto b = src->read(std::chrono::milliseconds(50));
    rows += b.samples.rows();
    if (b.finished) break;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rows, 300u);
  EXPECT_GT(wall, 0.25);
}

}  // namespace
}  // namespace rigtwin::daq
