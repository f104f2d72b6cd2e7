// Steady-window detection: start-up and run-down ramps are excluded, the plateau is found
// within a stated margin. Margin: the window may reach into a ramp only as far as the ramp
// stays within the tolerances (8 % amplitude, 2 % frequency: 0.08 s / 0.05 s of a 2 s ramp from
// 20 %), plus one block (4 cycles = 0.08 s at 50 Hz); we allow 0.25 s either side.
#include "rigtwin/daq/steady_window.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigtwin/model/error.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq {
namespace {

using test::make_motor_run;
using test::MotorRun;

constexpr double kMargin_s = 0.25;

void expect_plateau(const SteadyWindow& w, const MotorRun& run) {
  ASSERT_TRUE(w.found) << w.reason;
  const double start = run.ramp_s, end = run.ramp_s + run.plateau_s;
  EXPECT_NEAR(w.start_s, start, kMargin_s);
  EXPECT_NEAR(w.end_s, end, kMargin_s);
  EXPECT_NEAR(w.plateau_frequency_hz, run.plateau.frequency_hz, 0.01 * run.plateau.frequency_hz);
  EXPECT_NEAR(w.plateau_amplitude, run.plateau.amplitude, 0.05 * run.plateau.amplitude);
  EXPECT_LT(w.begin, w.end);
}

TEST(SteadyWindow, StartUpAndRunDownRampsExcluded) {
  MotorRun run;
  run.plateau = {0.5e-3, 50.0, 0.3, 0.1e-3};
  const auto rec = make_motor_run(run, 5000.0, 1e-5, 1);
  const SteadyWindow w = find_steady_window(rec.t, rec.y);
  expect_plateau(w, run);
  EXPECT_DOUBLE_EQ(rec.t[w.begin], w.start_s);
  EXPECT_DOUBLE_EQ(rec.t[w.end - 1], w.end_s);
}

TEST(SteadyWindow, AmplitudeOnlyRampExcluded) {
  MotorRun run;
  run.plateau = {1e-3, 40.0, 0.0, 0.0};
  run.ramp_frequency = false;
  run.ramp_s = 1.5;
  const auto rec = make_motor_run(run, 2000.0, 2e-5, 2);
  expect_plateau(find_steady_window(rec.t, rec.y), run);
}

TEST(SteadyWindow, RobustToSpikesDropoutsAndNonUniformTime) {
  MotorRun run;
  run.plateau = {0.5e-3, 50.0, 1.0, 0.0};
  auto rec = make_motor_run(run, 5000.0, 2e-5, 3);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::uniform_int_distribution<std::size_t> pick(0, rec.y.size() - 1);
  for (std::size_t k = 0; k < rec.y.size() / 200; ++k) rec.y[pick(rng)] += 10.0 * run.plateau.amplitude;
  for (std::size_t i = 20000; i < 20600; ++i) rec.y[i] = test::kNaN;  // 0.12 s dropout at 4 s
  for (std::size_t i = 0; i < rec.t.size(); ++i) rec.t[i] += jitter(rng) / 5000.0;
  expect_plateau(find_steady_window(rec.t, rec.y), run);
}

TEST(SteadyWindow, SteadyRecordIsKeptWhole) {
  const auto rec = test::make_record(test::SineTruth{}, 5000.0, 3.0, 1e-5, 5);
  const SteadyWindow w = find_steady_window(rec.t, rec.y);
  ASSERT_TRUE(w.found);
  EXPECT_LT(w.start_s, 0.1);
  EXPECT_GT(w.end_s, 2.9);
}

TEST(SteadyWindow, TooShortPlateauIsReportedNotFound) {
  MotorRun run;
  run.plateau = {0.5e-3, 50.0, 0.0, 0.0};
  run.plateau_s = 0.1;  // 5 cycles < min_cycles = 10
  const auto rec = make_motor_run(run, 5000.0, 1e-5, 6);
  const SteadyWindow w = find_steady_window(rec.t, rec.y);
  EXPECT_FALSE(w.found);
  EXPECT_FALSE(w.reason.empty());
  EXPECT_EQ(w.begin, 0u);  // the whole record, for the caller to flag
  EXPECT_EQ(w.end, rec.t.size());
}

TEST(SteadyWindow, BadInputIsAnInputError) {
  const std::vector<double> t{0.0, 1.0}, y{0.0};
  EXPECT_THROW((void)find_steady_window(t, y), InputError);
}

}  // namespace
}  // namespace rigtwin::daq
