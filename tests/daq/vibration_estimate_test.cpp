// The channel pipeline (steady window + four-parameter fit), tracking over windows, and the
// comparisons with the motor model (seed paper Eq. 2 with slip) and the eccentric calibration.
#include "rigtwin/daq/vibration_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rigtwin/model/error.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq {
namespace {

using test::make_motor_run;
using test::MotorRun;
using test::phase_diff;

TEST(VibrationEstimate, FitsThePlateauNotTheRamps) {
  MotorRun run;
  run.plateau = {0.6e-3, 47.3, 0.0, 0.05e-3};
  double plateau_phase = 0.0;
  const auto rec = make_motor_run(run, 5000.0, 2e-5, 1, &plateau_phase);
  const VibrationEstimate e = estimate_vibration(rec.t, rec.y);
  ASSERT_TRUE(e.window.found);
  EXPECT_TRUE(e.fit.converged);
  EXPECT_FALSE(e.fit.low_confidence);
  // Ramp edges inside the tolerance bias A by at most a few 1e-3 relative: allow 0.5 %.
  EXPECT_NEAR(e.fit.amplitude_m, 0.6e-3, 0.005 * 0.6e-3);
  EXPECT_NEAR(e.fit.frequency_hz, 47.3, 1e-3);
  EXPECT_NEAR(phase_diff(e.fit.phase_rad, plateau_phase), 0.0, 0.01);
  EXPECT_NEAR(e.fit.offset_m, 0.05e-3, 5.0 * e.fit.offset_u_m);

  // The whole record through the same fit is visibly worse: that is what the window buys.
  VibrationEstimateOptions whole;
  whole.find_steady_window = false;
  const VibrationEstimate w = estimate_vibration(rec.t, rec.y, whole);
  EXPECT_FALSE(w.window.found);
  EXPECT_EQ(w.window.end - w.window.begin, rec.t.size());
  EXPECT_GT(std::abs(w.fit.amplitude_m - 0.6e-3), 0.05 * 0.6e-3);
}

TEST(VibrationTrack, FollowsAFrequencyStep) {
  // 50 Hz for 3 s then 52 Hz for 3 s: 1 s windows see each.
  std::vector<double> t, y;
  double theta = 0.0;
  for (int i = 0; i < 6 * 2000; ++i) {
    const double ti = i / 2000.0;
    const double f = ti < 3.0 ? 50.0 : 52.0;
    if (i > 0) theta += 2.0 * model::kPi * f / 2000.0;
    t.push_back(ti);
    y.push_back(1e-3 * std::sin(theta));
  }
  const auto track = track_vibration(t, y, 1.0);
  ASSERT_EQ(track.size(), 6u);
  for (std::size_t k = 0; k < track.size(); ++k) {
    ASSERT_TRUE(track[k].ok) << track[k].error;
    EXPECT_NEAR(track[k].start_s, static_cast<double>(k), 1e-12);
    EXPECT_NEAR(track[k].fit.frequency_hz, k < 3 ? 50.0 : 52.0, 1e-6) << k;
    EXPECT_NEAR(track[k].fit.amplitude_m, 1e-3, 1e-9);
  }
  EXPECT_THROW((void)track_vibration(t, y, 0.0), InputError);
}

TEST(VibrationTrack, UnfittableWindowIsReportedNotThrown) {
  std::vector<double> t, y;
  for (int i = 0; i < 4000; ++i) {
    t.push_back(i / 1000.0);
    y.push_back(i >= 1000 && i < 2000 ? test::kNaN : 1e-3 * std::sin(2.0 * model::kPi * 25.0 * t.back()));
  }
  const auto track = track_vibration(t, y, 1.0);
  ASSERT_EQ(track.size(), 4u);
  EXPECT_TRUE(track[0].ok);
  EXPECT_FALSE(track[1].ok);  // all NaN
  EXPECT_FALSE(track[1].error.empty());
  EXPECT_TRUE(track[2].ok);
}

TEST(MotorComparison, ImpliedSlipFromEquationTwo) {
  // Nameplate 2880 r/min at 50 Hz; inverter at 40 Hz: f = 2880 x 40 / (60 x 50) = 38.4 Hz
  // (Eq. 2). A measurement 2 % below that implies an extra load slip of 0.02.
  const model::MotorModel motor{{2880.0, 50.0}, 0.01};
  SineFitResult measured;
  measured.frequency_hz = 38.4 * 0.98;
  measured.frequency_u_hz = 0.004;
  const MotorComparison c = compare_with_motor(measured, 40.0, motor);
  EXPECT_NEAR(c.nameplate_frequency_hz, 38.4, 1e-12);
  EXPECT_NEAR(c.predicted_frequency_hz, 38.4 * 0.99, 1e-12);
  EXPECT_NEAR(c.difference_hz, -0.384, 1e-12);
  EXPECT_NEAR(c.difference_sigma, -0.384 / 0.004, 1e-9);
  EXPECT_NEAR(c.implied_slip, 0.02, 1e-12);
  EXPECT_NEAR(c.implied_slip_u, 0.004 / 38.4, 1e-15);
  EXPECT_THROW((void)compare_with_motor(measured, 0.0, motor), InputError);
}

TEST(MotorComparison, FromARecordedSine) {
  // End to end: a sine at the slipped frequency, fitted, gives the slip back within its u.
  const model::MotorModel nameplate{{2880.0, 50.0}, 0.0};
  const double f_true = nameplate.excitation_frequency_hz(45.0) * (1.0 - 0.015);
  const auto rec = test::make_record({0.5e-3, f_true, 0.2, 0.0}, 5000.0, 4.0, 2e-5, 3);
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  const MotorComparison c = compare_with_motor(r, 45.0, nameplate);
  EXPECT_NEAR(c.implied_slip, 0.015, 4.0 * c.implied_slip_u);
  EXPECT_GT(c.implied_slip_u, 0.0);
}

TEST(AmplitudeComparison, AgainstEccentricCalibration) {
  const model::EccentricCalibration cal(
      {{0.0, {0.0, 0.0, 0.0}}, {100.0, {1.0e-3, 0.8e-3, 0.4e-3}}}, 20.0);
  SineFitResult measured;
  measured.amplitude_m = 0.42e-3;
  measured.amplitude_u_m = 0.01e-3;
  const AmplitudeComparison c = compare_with_calibration(measured, cal, 50.0, model::Axis::y);
  EXPECT_NEAR(c.predicted_amplitude_m, 0.4e-3, 1e-15);  // linear interpolation, y axis
  EXPECT_NEAR(c.difference_m, 0.02e-3, 1e-15);
  EXPECT_NEAR(c.relative_difference, 0.05, 1e-12);
  EXPECT_NEAR(c.difference_sigma, 2.0, 1e-9);
  EXPECT_THROW((void)compare_with_calibration(measured, cal, 150.0, model::Axis::y), InputError);
  EXPECT_THROW((void)compare_with_calibration(measured, model::EccentricCalibration{}, 50.0,
                                              model::Axis::x),
               InputError);
}

}  // namespace
}  // namespace rigtwin::daq
