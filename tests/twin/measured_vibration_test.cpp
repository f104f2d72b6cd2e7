// measured_vibration (twin/vibration.hpp): the carrying table's channels of an experiment's latest
// complete sensor run, fitted per axis (IEEE 1057, docs/daq-analysis.md), on real runs written
// with db::SensorRunWriter: synthetic sines S = A sin(2 pi f t + phi) (Eq. 1) with known A, f,
// phi and Gaussian noise, t = tick x resolution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/vibration.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

using test::SineChannel;
using test::SineRun;

// The virtual rig's noise (2 um) on a 0.3 mm, 20 Hz vibration, 2 kHz for 1.5 s (3000 samples).
constexpr double cNoise_m = 2e-6;
// Recovered values must lie within this many of the fit's own standard uncertainties.
constexpr double cK = 5.0;

class MeasuredVibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    conn = std::make_unique<db::Connection>(db::open_database((dir.path / "lab.db").string()));
    test::make_lab(*conn);  // experiment 1: top table
    middle_id = test::add_lab_experiment(*conn, db::CarryingTable::middle);
  }
  db::Experiment experiment(std::int64_t id) { return db::get_experiment(*conn, id); }

  /// Expects a TwinError(experiment) whose message contains `fragment`.
  void expect_refused(std::int64_t id, const std::string& fragment) {
    try {
      (void)measured_vibration(*conn, experiment(id));
      ADD_FAILURE() << "no TwinError for experiment " << id;
    } catch (const TwinError& e) {
      EXPECT_EQ(e.subject(), Subject::experiment) << e.what();
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.message();
    }
  }

  test::LabDir dir;
  std::unique_ptr<db::Connection> conn;
  std::int64_t middle_id = 0;
};

const MeasuredAxis* find_axis(const MeasuredVibration& mv, char axis) {
  for (const auto& a : mv.axes)
    if (a.axis == axis) return &a;
  return nullptr;
}

/// A, f, phi of `a` within cK standard uncertainties of the generated sine, and those
/// uncertainties no larger than the noise allows (so the tolerance means something).
void expect_recovers(const MeasuredAxis& a, const SineChannel& s) {
  const daq::SineFitResult& f = a.estimate.fit;
  SCOPED_TRACE(a.channel);
  ASSERT_TRUE(f.converged);
  // Least squares on n samples of white noise sigma: u(A) ~ sigma sqrt(2/n); allow 3x.
  const double u_a_expected = s.noise_m * std::sqrt(2.0 / static_cast<double>(f.samples_used));
  EXPECT_LT(f.amplitude_u_m, 3.0 * u_a_expected);
  EXPECT_GT(f.amplitude_u_m, u_a_expected / 3.0);
  EXPECT_NEAR(f.amplitude_m, s.amplitude_m, cK * f.amplitude_u_m);
  EXPECT_NEAR(f.frequency_hz, s.frequency_hz, cK * f.frequency_u_hz);
  EXPECT_LT(f.frequency_u_hz, 1e-3);
  EXPECT_NEAR(daq::wrap_phase(f.phase_rad - s.phase_rad), 0.0, cK * f.phase_u_rad);
  EXPECT_LT(f.phase_u_rad, 0.01);
}

TEST_F(MeasuredVibrationTest, UsesOnlyTheCarryingTablesChannels) {
  // The top table shakes harder and faster; the experiment sits on the middle table.
  const SineChannel top_x{"top.x", 1.0e-3, 35.0, 0.3, cNoise_m}, top_z{"top.z", 0.8e-3, 35.0, -1.0, cNoise_m};
  const SineChannel mid_x{"middle.x", 0.0, 0.0, 0.0, cNoise_m};  // at noise level
  const SineChannel mid_z{"middle.z", 0.3e-3, 20.0, 1.1, cNoise_m};
  const std::int64_t run = test::write_sine_run(*conn, middle_id, {top_x, top_z, mid_x, mid_z});

  const MeasuredVibration mv = measured_vibration(*conn, experiment(middle_id));
  EXPECT_EQ(mv.run_id, run);
  ASSERT_FALSE(mv.axes.empty());
  for (const auto& a : mv.axes) {
    EXPECT_EQ(a.channel.rfind("middle.", 0), 0u) << a.channel;
    EXPECT_EQ(a.channel, std::string("middle.") + a.axis);
  }
  const MeasuredAxis* z = find_axis(mv, 'z');
  ASSERT_NE(z, nullptr);
  EXPECT_TRUE(z->moves);
  expect_recovers(*z, mid_z);
  // The x axis at noise level (2 um noise, no sine) does not drive the twin.
  const MeasuredAxis* x = find_axis(mv, 'x');
  ASSERT_NE(x, nullptr);
  EXPECT_FALSE(x->moves) << "A = " << x->estimate.fit.amplitude_m;
  EXPECT_LT(x->estimate.fit.amplitude_m, 1e-6);
  const std::vector<TwinAxis> drive = mv.twin_axes();
  ASSERT_EQ(drive.size(), 1u);
  EXPECT_EQ(drive[0].axis, 'z');
  EXPECT_EQ(drive[0].amplitude_m, z->estimate.fit.amplitude_m);
  EXPECT_EQ(drive[0].frequency_hz, z->estimate.fit.frequency_hz);
  EXPECT_EQ(drive[0].phase_rad, z->estimate.fit.phase_rad);
  // The traces come with it: t = tick x resolution, the channel's own samples.
  EXPECT_EQ(mv.t_s.size(), 3000u);
  EXPECT_EQ(z->y_m.size(), mv.t_s.size());
  EXPECT_DOUBLE_EQ(mv.t_s[1] - mv.t_s[0], 1.0 / 2000.0);
}

// A channel of pure noise must not drive the twin at any noise level: "moves" is meant as
// "amplitude clearly above noise" (vibration.hpp). With 20 um of white noise (a plausible
// displacement gauge) the four-parameter fit locks onto the largest noise peak of ~1500
// frequency bins, whose amplitude is ~sqrt(2 ln 1500) = 3.8 standard uncertainties, so the
// rule "A > 1 um and A > 3 u" passes: measured here A = 1.7-2.3 um at 74-908 Hz, A/u = 3.3-4.6,
// for each of ten seeds. With seed 3 the twin would shake at 233 Hz with 2 um: Gamma =
// A (2 pi f)^2 / g = 0.44 (Eq. 17), close to the real axis' 0.48 (0.3 mm at 20 Hz). A bug of
// twin/src/vibration.cpp; this test fails until the rule accounts for the frequency search.
TEST_F(MeasuredVibrationTest, NoiseOnlyChannelDoesNotDriveAtTwentyMicronsOfNoise) {
  SineRun r;
  r.seed = 3;
  (void)test::write_sine_run(*conn, 1, {{"top.x", 0.0, 0.0, 0.0, 20e-6}, {"top.z", 0.3e-3, 20.0, 0.0, cNoise_m}}, r);
  const MeasuredVibration mv = measured_vibration(*conn, experiment(1));
  const MeasuredAxis* x = find_axis(mv, 'x');
  ASSERT_NE(x, nullptr);
  EXPECT_FALSE(x->moves) << "pure noise fitted as A = " << x->estimate.fit.amplitude_m << " m at "
                         << x->estimate.fit.frequency_hz << " Hz, u(A) = " << x->estimate.fit.amplitude_u_m;
  for (const TwinAxis& a : mv.twin_axes()) EXPECT_EQ(a.axis, 'z') << "the noise channel drives the twin";
}

TEST_F(MeasuredVibrationTest, RecoversEveryMovingAxisOfTheTopTable) {
  const SineChannel x{"top.x", 0.25e-3, 18.0, -2.5, cNoise_m}, y{"top.y", 0.12e-3, 18.0, 0.4, cNoise_m},
      z{"top.z", 0.5e-3, 22.0, 2.9, cNoise_m, 3e-3};  // z with an offset of 3 mm (the gauge's zero)
  (void)test::write_sine_run(*conn, 1, {x, y, z});
  const MeasuredVibration mv = measured_vibration(*conn, experiment(1));
  ASSERT_EQ(mv.axes.size(), 3u);
  for (const SineChannel& s : {x, y, z}) {
    const MeasuredAxis* a = find_axis(mv, s.channel.back());
    ASSERT_NE(a, nullptr) << s.channel;
    EXPECT_TRUE(a->moves);
    expect_recovers(*a, s);
  }
  EXPECT_EQ(mv.twin_axes().size(), 3u);
}

// A run whose first tick is 7 340 000 us (a log replayed from t = 7.34 s): phi is referred to
// tick 0 (db::SensorRunData::times_s()), not to the first sample, and `daq analyze --run`'s
// path (load_sensor_run -> times_s -> daq::estimate_vibration) gives the same phi.
TEST_F(MeasuredVibrationTest, PhaseIsReferredToTickZeroNotToTheFirstSample) {
  SineRun r;
  r.first_tick = 7'340'000;
  r.tick_resolution_s = 1e-6;
  const SineChannel z{"top.z", 0.3e-3, 20.0, 0.7, cNoise_m};
  const std::int64_t run = test::write_sine_run(*conn, 1, {z}, r);

  const MeasuredVibration mv = measured_vibration(*conn, experiment(1));
  ASSERT_EQ(mv.axes.size(), 1u);
  const MeasuredAxis& a = mv.axes.front();
  EXPECT_NEAR(mv.t_s.front(), 7.34, 1e-12);
  expect_recovers(a, z);
  // Referred to the first sample the phase would be phi + 2 pi f 7.34 s = phi + 0.8 turns.
  const double phi_first_sample = z.phase_rad + 2.0 * std::numbers::pi * z.frequency_hz * 7.34;
  EXPECT_GT(std::abs(daq::wrap_phase(a.estimate.fit.phase_rad - phi_first_sample)), 1.0);

  const db::SensorRunData data = db::load_sensor_run(*conn, run);
  const daq::VibrationEstimate analyze = daq::estimate_vibration(data.times_s(), data.channel_values_m(0));
  EXPECT_NEAR(daq::wrap_phase(analyze.fit.phase_rad - a.estimate.fit.phase_rad), 0.0, 1e-9);
  EXPECT_NEAR(analyze.fit.amplitude_m, a.estimate.fit.amplitude_m, 1e-15);
  EXPECT_NEAR(analyze.fit.frequency_hz, a.estimate.fit.frequency_hz, 1e-9);
}

TEST_F(MeasuredVibrationTest, UsesTheLatestCompleteRunOfTheExperiment) {
  const SineChannel first{"top.z", 0.3e-3, 20.0, 0.0, cNoise_m}, second{"top.z", 0.6e-3, 30.0, 1.0, cNoise_m},
      aborted{"top.z", 0.9e-3, 40.0, 2.0, cNoise_m};
  (void)test::write_sine_run(*conn, 1, {first});
  const std::int64_t latest = test::write_sine_run(*conn, 1, {second});
  SineRun killed;
  killed.status = db::RunStatus::aborted;
  (void)test::write_sine_run(*conn, 1, {aborted}, killed);
  (void)test::write_sine_run(*conn, middle_id, {{"middle.z", 1.2e-3, 25.0, 0.0, cNoise_m}});  // another experiment's
  const MeasuredVibration mv = measured_vibration(*conn, experiment(1));
  EXPECT_EQ(mv.run_id, latest);
  ASSERT_EQ(mv.axes.size(), 1u);
  expect_recovers(mv.axes.front(), second);
}

TEST_F(MeasuredVibrationTest, NoCompleteRunIsRefused) {
  expect_refused(1, "experiment 1 has no complete sensor run");
  SineRun killed;
  killed.status = db::RunStatus::aborted;
  (void)test::write_sine_run(*conn, 1, {{"top.z", 0.3e-3, 20.0, 0.0, cNoise_m}}, killed);
  (void)test::write_sine_run(*conn, middle_id, {{"middle.z", 0.3e-3, 20.0, 0.0, cNoise_m}});
  expect_refused(1, "experiment 1 has no complete sensor run");
}

TEST_F(MeasuredVibrationTest, RunWithoutTheCarryingTableNamesTheChannelsItHas) {
  (void)test::write_sine_run(*conn, middle_id,
                             {{"top.x", 0.3e-3, 20.0, 0.0, cNoise_m}, {"top.z", 0.3e-3, 20.0, 0.0, cNoise_m}});
  expect_refused(middle_id, "has channels top.x,top.z but none of the carrying table 'middle'");
}

TEST_F(MeasuredVibrationTest, NothingVibratingIsRefused) {
  (void)test::write_sine_run(*conn, middle_id,
                             {{"middle.x", 0.0, 0.0, 0.0, cNoise_m}, {"middle.z", 0.0, 0.0, 0.0, cNoise_m},
                              {"top.z", 0.5e-3, 20.0, 0.0, cNoise_m}});  // only the other table shakes
  expect_refused(middle_id, "no channel of the 'middle' table vibrates");
}

TEST_F(MeasuredVibrationTest, AnAccelerometerDrivesAnAxisNoDisplacementSensorMeasured) {
  // Issue 18: the top table's z measured only by an accelerometer (a = -A w^2 sin(w t + phi)),
  // its x by both: x comes from the displacement sensor, z from the accelerometer, as the
  // displacement of the same motion (daq/acceleration.hpp) with the trace in metres.
  const double A = 0.3e-3, f = 20.0, phi = 0.8, w = 2 * 3.14159265358979323846 * f;
  const SineChannel x{"top.x", 0.2e-3, f, -0.5, cNoise_m}, x_acc{"top.x.accel", 0.2e-3 * w * w, f, -0.5 + 3.14159265358979323846, 0.05};
  const SineChannel z_acc{"top.z.accel", A * w * w, f, phi - 3.14159265358979323846, 0.05};
  (void)test::write_sine_run(*conn, 1, {x, x_acc, z_acc});
  const MeasuredVibration mv = measured_vibration(*conn, experiment(1));
  ASSERT_EQ(mv.axes.size(), 2u);
  const MeasuredAxis* ax = find_axis(mv, 'x');
  const MeasuredAxis* az = find_axis(mv, 'z');
  ASSERT_TRUE(ax && az);
  EXPECT_EQ(ax->channel, "top.x");  // the displacement sensor wins where there is one
  EXPECT_EQ(az->channel, "top.z.accel");
  ASSERT_TRUE(az->moves);
  const daq::SineFitResult& fz = az->estimate.fit;
  EXPECT_NEAR(fz.amplitude_m, A, cK * fz.amplitude_u_m);
  EXPECT_NEAR(fz.frequency_hz, f, cK * fz.frequency_u_hz);
  EXPECT_NEAR(daq::wrap_phase(fz.phase_rad - phi), 0.0, cK * fz.phase_u_rad);
  // The trace is displacement: its peak near A, not A w^2.
  double peak = 0;
  for (double v : az->y_m) peak = std::max(peak, std::abs(v));
  EXPECT_NEAR(peak, A, 0.05 * A);
  EXPECT_EQ(mv.twin_axes().size(), 2u);
}

}  // namespace
}  // namespace rigtwin::twin
