// The stroboscopic measurement of a vibrate stage and its stop rule (issue 14; sim/build.hpp
// StrobeSample, scene keys strobe_period_s, strobe_first_s, settle_window_cycles,
// settle_tolerance) and the C1 fade-out of the container motion that ends a vibration stopped
// early (motion.hpp, ContainerMotion::fade_start_s).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene_writer.hpp"

namespace rigtwin::sim {
namespace {

const std::filesystem::path cStrobeBase = std::filesystem::temp_directory_path();

// 150 mono 300 um particles settled, then vibrated along z (A 40 um, 100 Hz: Gamma 1.6).
std::string strobe_scene(const std::string& vibrate_extra, double vibrate_s = 0.05) {
  return R"(
[scene]
name = "strobe"
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
restitution = 0.5
friction = 0.3
[time_step]
fixed_s = 2e-6
[container]
diameter_m = 3e-3
height_m = 10e-3
[particles]
count = 150
[particles.psd]
kind = "mono"
diameter_m = 300e-6
[insertion]
method = "random"
seed = 5
solid_fraction = 0.2
[[stages]]
kind = "settle"
max_time_s = 0.03
check_interval_s = 5e-3
[[stages]]
kind = "vibrate"
max_time_s = )" + std::to_string(vibrate_s) + R"(
check_interval_s = 4e-3
)" + vibrate_extra + R"(
[stages.motion.z]
law = "sine"
amplitude_m = 40e-6
frequency_hz = 100
[[stages]]
kind = "rest"
max_time_s = 0.004
[output]
series_csv = false
dump = false
vtk = false
)";
}

TEST(Strobe, SamplesOncePerPeriodAtTheGivenPhase) {
  const SceneSpec s = parse_scene(strobe_scene("strobe_period_s = 0.01\nstrobe_first_s = 0.0025\n"), "s.toml", cStrobeBase);
  const RunReport r = run_scene(s, RunOptions{});
  ASSERT_EQ(r.stages.size(), 3u);
  const StageReport& v = r.stages[1];
  // 2.5, 12.5, 22.5, 32.5, 42.5 ms after the stage start: the top of sin(2 pi 100 t).
  ASSERT_EQ(v.strobe.size(), 5u);
  for (std::size_t n = 0; n < v.strobe.size(); ++n) {
    EXPECT_NEAR(v.strobe[n].stage_time_s, 0.0025 + 0.01 * static_cast<double>(n), 1e-6) << n;  // within dt / 2
    EXPECT_NEAR(v.strobe[n].t_s - v.strobe[n].stage_time_s, v.start_time_s, 1e-12);
    ASSERT_TRUE(v.strobe[n].bed.bulk.has_value());
    EXPECT_GT(v.strobe[n].bed.bulk->packing_density, 0.3);
    EXPECT_LT(v.strobe[n].bed.bulk->packing_density, 0.7);
  }
  EXPECT_FALSE(v.settled);
  EXPECT_NEAR(v.end_time_s - v.start_time_s, 0.05, 1e-9);  // to max_time_s
}

TEST(Strobe, StrobeDoesNotChangeTheRun) {
  // The strobe only measures: the same scene with and without it ends in the same state.
  const SceneSpec plain = parse_scene(strobe_scene(""), "s.toml", cStrobeBase);
  const SceneSpec strobed = parse_scene(strobe_scene("strobe_period_s = 0.01\nstrobe_first_s = 0.0031\n"), "s.toml",
                                        cStrobeBase);
  const RunReport a = run_scene(plain, RunOptions{});
  const RunReport b = run_scene(strobed, RunOptions{});
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.kinetic_energy_j, b.kinetic_energy_j);
  ASSERT_TRUE(a.measurements.bulk && b.measurements.bulk);
  EXPECT_EQ(a.measurements.bulk->packing_density, b.measurements.bulk->packing_density);
}

TEST(Strobe, StopRuleEndsTheStageWithAFadeOut) {
  // A tolerance no series can miss: settled as soon as two windows of 2 readings exist, i.e. at
  // the 4th reading (32.5 ms), then one period of fade-out (10 ms).
  const SceneSpec s = parse_scene(
      strobe_scene("strobe_period_s = 0.01\nstrobe_first_s = 0.0025\nsettle_window_cycles = 2\nsettle_tolerance = 1e6\n"),
      "s.toml", cStrobeBase);
  const RunReport r = run_scene(s, RunOptions{});
  const StageReport& v = r.stages[1];
  EXPECT_TRUE(v.settled);
  ASSERT_EQ(v.strobe.size(), 4u);
  EXPECT_NE(v.stop_reason.find("settled"), std::string::npos) << v.stop_reason;
  EXPECT_TRUE(std::isfinite(v.settle_statistic));
  EXPECT_NEAR(v.end_time_s - v.start_time_s, 0.0325 + 0.01, 1e-6);
  EXPECT_EQ(r.particles_lost, 0u);
  EXPECT_LT(r.max_overlap_over_radius, 0.05);  // no jump of the walls at the stop
}

TEST(Strobe, StopRuleThatNeverSettlesRunsToTheCap) {
  // A zero-scatter rule cannot be met by a bed that still moves: tolerance 1e-12 of the scatter.
  const SceneSpec s = parse_scene(
      strobe_scene("strobe_period_s = 0.01\nstrobe_first_s = 0.0025\nsettle_window_cycles = 2\nsettle_tolerance = 1e-12\n"),
      "s.toml", cStrobeBase);
  const RunReport r = run_scene(s, RunOptions{});
  EXPECT_FALSE(r.stages[1].settled);
  EXPECT_EQ(r.stages[1].strobe.size(), 5u);
  EXPECT_NE(r.stages[1].stop_reason.find("max_time_s"), std::string::npos);
}

TEST(Strobe, SceneKeysAreCheckedAndRoundTrip) {
  auto error_of = [](const std::string& extra, double vibrate_s = 0.05) {
    try {
      (void)parse_scene(strobe_scene(extra, vibrate_s), "s.toml", cStrobeBase);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("settle_window_cycles = 3\nsettle_tolerance = 0.5\n").find("strobe_period_s"), std::string::npos);
  EXPECT_NE(error_of("strobe_period_s = 0.01\nsettle_window_cycles = 2.5\nsettle_tolerance = 0.5\n").find("whole number"),
            std::string::npos);
  EXPECT_NE(error_of("strobe_period_s = 0.01\nsettle_window_cycles = 3\n").find("settle_tolerance"), std::string::npos);
  // Two windows of 3 readings take 60 ms: longer than a 50 ms stage.
  const std::string too_long = error_of("strobe_period_s = 0.01\nsettle_window_cycles = 3\nsettle_tolerance = 0.5\n");
  EXPECT_NE(too_long.find("settle_window_cycles"), std::string::npos) << too_long;
  EXPECT_NE(too_long.find("max_time_s"), std::string::npos) << too_long;
  EXPECT_NE(error_of("strobe_period_s = -1\n").find("strobe_period_s"), std::string::npos);

  const SceneSpec s = parse_scene(
      strobe_scene("strobe_period_s = 0.01\nstrobe_first_s = 0.0025\nsettle_window_cycles = 2\nsettle_tolerance = 0.5\n"),
      "s.toml", cStrobeBase);
  EXPECT_EQ(parse_scene(write_scene(s, cStrobeBase), "s.toml", cStrobeBase), s);
  EXPECT_DOUBLE_EQ(s.stages[1].strobe_period_s, 0.01);
  EXPECT_DOUBLE_EQ(s.stages[1].settle_window_cycles, 2.0);
  // Without a strobe the written scene has none of the keys (scenes read as before).
  const SceneSpec plain = parse_scene(strobe_scene(""), "s.toml", cStrobeBase);
  EXPECT_EQ(write_scene(plain, cStrobeBase).find("strobe_period_s"), std::string::npos);
  EXPECT_EQ(write_scene(plain, cStrobeBase).find("settle_window_cycles"), std::string::npos);
}

TEST(Fade, MotionFadesOutContinuouslyInPositionAndVelocity) {
  // e(t) = (1 + cos(pi u)) / 2 over one period after t0: D and D' continuous at both ends, D' the
  // derivative of D (central difference), zero motion after the fade.
  ContainerMotion m;
  m.axes[2] = SineMotion{50e-6, 30.0, 0.4, 0.0, 0.0};
  ContainerMotion f = m;
  const double t0 = 0.1, len = 1.0 / 30.0;
  f.fade_start_s = t0;
  f.fade_length_s = len;
  EXPECT_EQ(f.displacement(t0 - 1e-3).z, m.displacement(t0 - 1e-3).z);
  EXPECT_NEAR(f.displacement(t0 + 1e-9).z, m.displacement(t0 + 1e-9).z, 1e-15);  // e = 1 - O(u^2)
  EXPECT_NEAR(f.velocity(t0 + 1e-9).z, m.velocity(t0 + 1e-9).z, 1e-9);
  EXPECT_NEAR(f.displacement(t0 + len - 1e-9).z, 0.0, 1e-12);
  EXPECT_NEAR(f.velocity(t0 + len - 1e-9).z, 0.0, 1e-6);
  EXPECT_EQ(f.displacement(t0 + len + 1e-3).z, 0.0);
  EXPECT_EQ(f.velocity(t0 + len + 1e-3).z, 0.0);
  const double h = 1e-7;
  for (double t = t0 + 1e-3; t < t0 + len; t += 3e-3) {
    const double numeric = (f.displacement(t + h).z - f.displacement(t - h).z) / (2.0 * h);
    EXPECT_NEAR(f.velocity(t).z, numeric, 1e-6 * 50e-6 * 2.0 * std::numbers::pi * 30.0 + 1e-9) << t;
  }
  // The speed bound of the energy check still bounds the faded motion.
  double peak = 0.0;
  for (double t = t0; t < t0 + len; t += 1e-4) peak = std::max(peak, std::abs(f.velocity(t).z));
  EXPECT_LE(peak, f.peak_speed());
}

}  // namespace
}  // namespace rigtwin::sim
