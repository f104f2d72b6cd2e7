// The series drive (twin/drive.hpp, docs/twin.md "The measured motion"): the zero-phase low-pass
// against the analytic Butterworth response, the replayed wall motion against the measured
// fundamental + 2nd harmonic, a pure sine replayed as the sine drive, the bad inputs, and a twin
// run driven by the measured series (its own content hash, drive_series = 1).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/twin/drive.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "rigtwin/twin/lowpass.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

constexpr double cPi = std::numbers::pi;

/// {amplitude, phase} of y at f by least squares on sin and cos (whole periods, uniform t:
/// the projections are then independent of the other harmonics).
std::pair<double, double> component(const std::vector<double>& t, const std::vector<double>& y, double f) {
  double ss = 0.0, sc = 0.0, cc = 0.0, ys = 0.0, yc = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double s = std::sin(2.0 * cPi * f * t[i]), c = std::cos(2.0 * cPi * f * t[i]);
    ss += s * s;
    sc += s * c;
    cc += c * c;
    ys += y[i] * s;
    yc += y[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;  // y ~ a sin + b cos
  return {std::hypot(a, b), std::atan2(b, a)};
}

double wrap(double p) { return std::remainder(p, 2.0 * cPi); }

/// A measured channel: A [sin(w t + phi) + h2 sin(2 (w t + phi) + phi2)] + offset + noise at
/// 2 kHz, with the fitted fundamental and steady window from daq::estimate_vibration, as
/// measured_vibration() hands them over.
struct Measured {
  MeasuredTrace trace;
  TwinAxis fit;
};
Measured measured(double a, double f, double phi, double h2, double phi2, double noise, double duration_s = 1.5,
                  std::uint32_t seed = 5) {
  Measured m;
  m.trace.axis = 'z';
  m.trace.channel = "top.z";
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < static_cast<int>(duration_s * 2000.0); ++i) {
    const double t = i / 2000.0, p = 2.0 * cPi * f * t + phi;
    m.trace.t_s.push_back(t);
    m.trace.y_m.push_back(a * (std::sin(p) + h2 * std::sin(2.0 * p + phi2)) + 0.3e-3 + noise * n01(rng));
  }
  const daq::VibrationEstimate e = daq::estimate_vibration(m.trace.t_s, m.trace.y_m);
  m.trace.steady_start_s = e.window.start_s;
  m.trace.steady_end_s = e.window.end_s;
  m.fit = {'z', e.fit.amplitude_m, e.fit.frequency_hz, e.fit.phase_rad};
  return m;
}

/// The samples of the steady part (envelope 1: one ramp period in from each end).
void steady_part(const TwinMotionSamples& s, double period, double length_s, std::vector<double>& t,
                 std::vector<double>& y) {
  for (std::size_t i = 0; i < s.times_s.size(); ++i) {
    if (s.times_s[i] >= period && s.times_s[i] <= length_s - period) {
      t.push_back(s.times_s[i]);
      y.push_back(s.displacement_m[i]);
    }
  }
}

TEST(ZeroPhaseLowpass, GainIsTheSquaredButterworthResponseAndThePhaseIsKept) {
  // 20, 100 (= fc) and 200 Hz at 2 kHz: G = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^8),
  // 1 - 2.5e-6, 1/2 and 3.6e-3 (bilinear warping), each at its own phase; a DC level passes.
  const double fs = 2000.0, fc = 100.0;
  const std::vector<std::array<double, 3>> parts{{20.0, 1.0, 0.3}, {100.0, 0.5, -1.1}, {200.0, 0.4, 2.0}};
  std::vector<double> t, y;
  for (int i = 0; i < 4000; ++i) {
    t.push_back(i / fs);
    double v = 0.25;
    for (const auto& [f, a, p] : parts) v += a * std::sin(2.0 * cPi * f * t.back() + p);
    y.push_back(v);
  }
  const std::vector<double> out = zero_phase_lowpass(y, fs, fc);
  ASSERT_EQ(out.size(), y.size());
  // The middle 1 s (20 whole periods of 20 Hz), clear of the ends.
  const std::vector<double> tm(t.begin() + 1000, t.begin() + 3000), ym(out.begin() + 1000, out.begin() + 3000);
  for (const auto& [f, a, p] : parts) {
    const double g = zero_phase_lowpass_gain(f, fs, fc);
    const auto [amp, phase] = component(tm, ym, f);
    EXPECT_NEAR(amp, g * a, 1e-4 * a) << f << " Hz";
    EXPECT_NEAR(wrap(phase - p), 0.0, 1e-3) << f << " Hz";
  }
  EXPECT_NEAR(zero_phase_lowpass_gain(100.0, fs, fc), 0.5, 1e-12);
  EXPECT_NEAR(zero_phase_lowpass_gain(20.0, fs, fc), 1.0, 3e-6);
  double mean = 0.0;
  for (const double v : ym) mean += v / static_cast<double>(ym.size());
  EXPECT_NEAR(mean, 0.25, 1e-3);
  EXPECT_THROW((void)zero_phase_lowpass(y, fs, 1000.0), TwinError);  // at Nyquist
}

TEST(SeriesDrive, ReplaysTheMeasuredFundamentalAndSecondHarmonic) {
  // 20 Hz, 0.5 mm, phi 0.7, a 2nd harmonic of 20 % at phi2 = 0.5, 1 um noise, 0.3 mm offset. The
  // replay (low-pass 5 f = 100 Hz: gain 0.99934 at 2 f) must give, in its steady part, the
  // noise-free trace within 1 % of A at every sample (noise after the filter: ~0.3 um rms), and
  // the harmonic's amplitude within 0.5 % of A and its phase within 0.02 rad.
  const double a = 0.5e-3, f = 20.0, phi = 0.7, h2 = 0.2, phi2 = 0.5;
  const Measured m = measured(a, f, phi, h2, phi2, 1e-6);
  for (const double length_s : {0.5, 2.5}) {  // within the record, and repeated (the record holds 1.5 s)
    const TwinMotionSamples s = series_motion_samples(m.trace, m.fit, length_s, 1.0 / f, 5.0);
    ASSERT_GE(s.times_s.size(), static_cast<std::size_t>(length_s * f * 64.0));
    EXPECT_DOUBLE_EQ(s.displacement_m.front(), 0.0);  // the envelope: at rest at both ends
    EXPECT_DOUBLE_EQ(s.displacement_m.back(), 0.0);
    EXPECT_DOUBLE_EQ(s.times_s.back(), length_s);
    std::vector<double> t, y;
    steady_part(s, 1.0 / f, length_s, t, y);
    double worst = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double p = 2.0 * cPi * f * t[i] + phi;
      worst = std::max(worst, std::abs(y[i] - a * (std::sin(p) + h2 * std::sin(2.0 * p + phi2))));
    }
    EXPECT_LT(worst, 0.01 * a) << length_s << " s";
    const auto [a1, p1] = component(t, y, f);
    const auto [a2, p2] = component(t, y, 2.0 * f);
    EXPECT_NEAR(a1, a, 0.005 * a) << length_s << " s";
    EXPECT_NEAR(wrap(p1 - phi), 0.0, 0.02) << length_s << " s";
    EXPECT_NEAR(a2, h2 * a, 0.005 * a) << length_s << " s";
    EXPECT_NEAR(wrap(p2 - (2.0 * phi + phi2)), 0.0, 0.02) << length_s << " s";
  }
}

TEST(SeriesDrive, APureSineReplaysAsTheSineDrive) {
  // A sine log (1 um noise, the virtual rig's default): the series drive is the sine drive of the fit within 1 % of A at
  // every steady sample, and its own fundamental has the fit's A within 1 % and phi within 0.01 rad.
  const double f = 40.0, length_s = 10.0 / f;
  const Measured m = measured(0.3e-3, f, 1.2, 0.0, 0.0, 1e-6);
  const TwinMotionSamples s = series_motion_samples(m.trace, m.fit, length_s, 1.0 / f, 5.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.times_s.size(); ++i) {
    const double sine = m.fit.amplitude_m * twin_envelope(s.times_s[i], length_s, 1.0 / f) *
                        std::sin(2.0 * cPi * f * s.times_s[i] + m.fit.phase_rad);
    worst = std::max(worst, std::abs(s.displacement_m[i] - sine));
  }
  EXPECT_LT(worst, 0.01 * m.fit.amplitude_m);
  std::vector<double> t, y;
  steady_part(s, 1.0 / f, length_s, t, y);
  const auto [a1, p1] = component(t, y, m.fit.frequency_hz);
  EXPECT_NEAR(a1, m.fit.amplitude_m, 0.01 * m.fit.amplitude_m);
  EXPECT_NEAR(wrap(p1 - m.fit.phase_rad), 0.0, 0.01);
}

template <class F>
void expect_drive_error(F&& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no TwinError (" << fragment << ")";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::drive) << e.message();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.message();
  }
}

TEST(SeriesDrive, BadTracesAreRefusedNamingTheChannel) {
  const double f = 20.0;
  Measured m = measured(0.5e-3, f, 0.0, 0.2, 0.0, 1e-6);
  // A short gap (4 samples, 2 ms = 0.04 periods) is filled: the fitted sine plus the residual.
  Measured gap = m;
  for (std::size_t i = 1000; i < 1004; ++i) gap.trace.y_m[i] = std::nan("");
  const TwinMotionSamples full = series_motion_samples(m.trace, m.fit, 0.5, 1.0 / f, 5.0);
  const TwinMotionSamples filled = series_motion_samples(gap.trace, gap.fit, 0.5, 1.0 / f, 5.0);
  ASSERT_EQ(full.times_s.size(), filled.times_s.size());
  for (std::size_t i = 0; i < full.times_s.size(); ++i) {
    EXPECT_NEAR(filled.displacement_m[i], full.displacement_m[i], 0.005 * 0.5e-3) << full.times_s[i];
  }
  // 40 ms missing (0.8 periods): refused.
  for (std::size_t i = 1000; i < 1080; ++i) gap.trace.y_m[i] = std::nan("");
  expect_drive_error([&] { (void)series_motion_samples(gap.trace, gap.fit, 0.5, 1.0 / f, 5.0); }, "channel top.z");
  // A steady window of 0.1 s (2 periods): nothing to repeat.
  Measured shortrun = m;
  shortrun.trace.steady_end_s = shortrun.trace.steady_start_s + 0.1;
  expect_drive_error([&] { (void)series_motion_samples(shortrun.trace, shortrun.fit, 0.5, 1.0 / f, 5.0); },
                     "channel top.z");
  // A series drive on an axis whose channel is not among the traces.
  const TwinBed bed =
      plan_twin_bed(test::lab_powder(), test::lab_container(), test::cLabFill_m, 0.55, test::small_options());
  TwinOptions o = test::predict_options();
  o.drive = Drive::series;
  const std::vector<TwinAxis> axes{{'x', 0.3e-3, 20.0, 0.0}};
  expect_drive_error([&] { (void)vibrate_scene(bed, o, "/tmp", "x.ckpt", axes, {m.trace}); },
                     "axis x (0.3 mm at 20 Hz) has no measured channel (channels given: top.z)");
  expect_drive_error([&] { (void)drive_from_string("measured"); }, "got 'measured'");
}

TEST(SeriesDrive, TwinRunReplaysTheMeasuredSeriesUnderItsOwnHash) {
  // The lab with a 40 Hz, 0.3 mm z motion with a 20 % 2nd harmonic: the sine twin and the series
  // twin are two runs (the samples in the scene text differ, so does the content hash); the
  // series run says so in its results; the strobe stays where the fitted phase puts it.
  test::SettledLab lab;
  test::SineChannel z{"top.z", 0.3e-3, 40.0, 1.2, 2e-6};
  z.harmonic2 = 0.2;
  z.harmonic2_phase_rad = 0.5;
  (void)test::write_sine_run(lab.conn(), 1, {{"top.x", 0.0, 0.0, 0.0, 2e-6}, z});
  TwinOptions o = test::predict_options();
  const ExperimentTwin sine = twin_experiment(lab.conn(), lab.context(), 1, o);
  o.drive = Drive::series;
  const ExperimentTwin series = twin_experiment(lab.conn(), lab.context(), 1, o);
  EXPECT_FALSE(series.run.reused);
  EXPECT_NE(series.run.record.content_hash, sine.run.record.content_hash);
  EXPECT_NE(series.prediction.record.content_hash, sine.prediction.record.content_hash);
  EXPECT_EQ(series.run.record.result("drive_series"), std::optional<double>(1.0));
  EXPECT_EQ(sine.run.record.result("drive_series"), std::optional<double>(0.0));
  EXPECT_NE(series.run.record.scene_text.find("measured series"), std::string::npos);
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM simulations WHERE kind = 'twin'"), 2);
  const sim::SceneSpec a = sim::parse_scene(sine.run.record.scene_text, "twin.toml", lab.dir());
  const sim::SceneSpec b = sim::parse_scene(series.run.record.scene_text, "twin.toml", lab.dir());
  EXPECT_EQ(a.stages.front().strobe_first_s, b.stages.front().strobe_first_s);
  EXPECT_EQ(a.stages.front().strobe_period_s, b.stages.front().strobe_period_s);
  // Again: the stored series run is reused.
  EXPECT_TRUE(twin_experiment(lab.conn(), lab.context(), 1, o).run.reused);
}

TEST(SeriesDrive, ALongDropoutIsRefusedBeforeAnythingRuns) {
  test::SettledLab lab;
  test::SineChannel z{"top.z", 0.3e-3, 40.0, 1.2, 2e-6};
  z.gap_start_s = 0.7;
  z.gap_s = 0.02;  // 40 samples, 0.8 periods
  (void)test::write_sine_run(lab.conn(), 1, {z});
  TwinOptions o = test::predict_options();
  o.drive = Drive::series;
  const std::int64_t before = test::count_rows(lab.conn(), "SELECT count(*) FROM simulations");
  expect_drive_error([&] { (void)twin_experiment(lab.conn(), lab.context(), 1, o); }, "channel top.z");
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM simulations"), before);
}

}  // namespace
}  // namespace rigtwin::twin
