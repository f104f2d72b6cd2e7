// The twin's typed scenes (twin/scene.hpp, scene_spec.cpp): built as sim::SceneSpec, written by
// sim::write_scene, and read back equal by sim::parse_scene — the stored text is exactly what
// runs, and a renamed scene key breaks these tests instead of the twin (issue 13).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "rigtwin/sim/scene.hpp"
#include "rigtwin/sim/scene_writer.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::test {
namespace {

namespace fs = std::filesystem;

db::Powder powder(db::PsdKind kind) {
  db::Powder p;
  p.id = 1;
  p.name = "p";
  p.material_key = "316L";
  p.particle_density_kg_m3 = 7980.0;
  p.psd_kind = kind;
  p.psd_diameter_m = 300e-6;
  p.psd_mean_m = 300e-6;
  p.psd_std_m = 30e-6;
  p.psd_geometric_mean_m = 280e-6;
  p.psd_geometric_std = 1.15;
  p.psd_table_diameter_m = {200e-6, 260e-6, 300e-6, 340e-6, 420e-6};
  p.psd_table_cumulative_percent = {0.0, 20.0, 50.0, 85.0, 100.0};
  return p;
}

db::Container container() {
  db::Container c;
  c.id = 1;
  c.name = "c";
  c.inner_diameter_m = 30e-3;
  c.height_m = 60e-3;
  return c;
}

twin::TwinBed bed(db::PsdKind kind) {
  twin::TwinOptions o;
  o.target_particles = 300;
  return twin::plan_twin_bed(powder(kind), container(), 10e-3, 0.55, o);
}

struct TempFolder {
  fs::path path;
  TempFolder() {
    path = fs::temp_directory_path() / ("rigtwin-scene-spec-" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void expect_round_trip(const sim::SceneSpec& s, const fs::path& base) {
  const std::string text = twin::scene_text(s, base);
  const sim::SceneSpec back = sim::parse_scene(text, s.file.string(), base);
  EXPECT_TRUE(back == s) << text;
  // Section by section, so a failure says where.
  EXPECT_TRUE(back.materials == s.materials);
  EXPECT_TRUE(back.contact == s.contact);
  EXPECT_TRUE(back.time_step == s.time_step);
  EXPECT_TRUE(back.container == s.container);
  EXPECT_TRUE(back.insertion == s.insertion);
  EXPECT_TRUE(back.particles == s.particles);
  EXPECT_TRUE(back.stages == s.stages);
  EXPECT_TRUE(back.measure == s.measure);
  EXPECT_TRUE(back.output == s.output);
  EXPECT_EQ(twin::scene_text(back, base), text);  // a fixed point: the stored text is canonical
}

TEST(TwinSceneSpec, SettleScenesOfEveryPsdKindReadBackEqual) {
  TempFolder dir;
  for (const db::PsdKind kind : {db::PsdKind::mono, db::PsdKind::gaussian, db::PsdKind::lognormal,
                                 db::PsdKind::measured}) {
    SCOPED_TRACE(static_cast<int>(kind));
    const twin::TwinBed b = bed(kind);
    const sim::SceneSpec s = twin::settle_scene(b, twin::TwinOptions{});
    ASSERT_EQ(s.stages.size(), 1u);
    EXPECT_EQ(s.stages[0].checkpoint, "settled.ckpt");
    EXPECT_EQ(s.particles.count, b.particle_count);
    EXPECT_EQ(s.insertion.method, sim::InsertionSpec::Method::random);
    expect_round_trip(s, dir.path);
  }
}

TEST(TwinSceneSpec, VibrateScenesWithMeasuredAxesReadBackEqual) {
  TempFolder dir;
  fs::create_directories(dir.path / "twin" / "beds" / "h");
  std::ofstream(dir.path / "twin" / "beds" / "h" / "settled.ckpt") << "placeholder";  // the parser checks it exists
  const twin::TwinBed b = bed(db::PsdKind::gaussian);
  twin::TwinOptions o;
  o.cycles = 3.0;
  o.settle_window_cycles = 0.0;  // 3 cycles: no room for the stop rule
  const std::vector<twin::TwinAxis> axes = {{'x', 0.31e-3, 19.2, 0.4}, {'z', 0.29e-3, 19.2, -1.1}};
  const sim::SceneSpec s = twin::vibrate_scene(b, o, dir.path, "twin/beds/h/settled.ckpt", axes);
  // The strobe: once per period of z (19.2 Hz), first at z's upward zero crossing after the ramp.
  EXPECT_NEAR(s.stages[0].strobe_period_s, 1.0 / 19.2, 1e-12);
  EXPECT_NEAR(std::sin(2.0 * std::numbers::pi * 19.2 * s.stages[0].strobe_first_s - 1.1), 0.0, 1e-9);
  EXPECT_EQ(s.stages[0].settle_window_cycles, 0.0);
  // With the stop rule (default window 6): its two windows and the fits' 8 readings need the cap.
  twin::TwinOptions ruled;
  ruled.cycles = 25.0;
  const sim::SceneSpec r = twin::vibrate_scene(b, ruled, dir.path, "twin/beds/h/settled.ckpt", axes);
  EXPECT_EQ(r.stages[0].settle_window_cycles, 6.0);
  EXPECT_DOUBLE_EQ(r.stages[0].settle_tolerance, 1.0);
  EXPECT_NEAR(r.stages[0].min_time_s, r.stages[0].strobe_first_s + 6.5 / 19.2, 1e-9);
  EXPECT_EQ(sim::parse_scene(twin::scene_text(r, dir.path), "twin.toml", dir.path), r);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].kind, sim::StageSpec::Kind::vibrate);
  EXPECT_EQ(s.insertion.path, dir.path / "twin/beds/h/settled.ckpt");
  // x and z driven by their samples, y still.
  EXPECT_TRUE(std::holds_alternative<sim::SampledMotion>(s.stages[0].motion.axes[0]));
  EXPECT_TRUE(std::holds_alternative<sim::NoMotion>(s.stages[0].motion.axes[1]));
  EXPECT_TRUE(std::holds_alternative<sim::SampledMotion>(s.stages[0].motion.axes[2]));
  expect_round_trip(s, dir.path);
  // The stored text names the checkpoint relative to the project folder (a folder can move).
  EXPECT_NE(twin::scene_text(s, dir.path).find("\"twin/beds/h/settled.ckpt\""), std::string::npos);
}

TEST(TwinSceneSpec, ABaseSceneGivesItsMaterialContactModelAndTimeStep) {
  TempFolder dir;
  twin::TwinOptions o;
  o.base = sim::SceneSpec{};
  sim::MaterialProps m;
  m.name = "glass";
  m.youngs_modulus_pa = 6.3e10;
  m.poisson_ratio = 0.24;
  m.density_kg_m3 = 2500.0;
  m.restitution = 0.8;
  m.friction = 0.25;
  m.rolling_friction = 0.01;
  o.base->materials = {m};
  o.base->contact.normal = sim::NormalModel::hertz_brilliantov;
  o.base->contact.rolling = sim::RollingModel::epsd;
  o.base->time_step.fixed_s = 1e-6;
  const twin::TwinBed b = twin::plan_twin_bed(powder(db::PsdKind::mono), container(), 10e-3, 0.55, o);
  const sim::SceneSpec s = twin::settle_scene(b, o);
  EXPECT_EQ(s.materials.at(0).name, "glass-twin");
  EXPECT_EQ(s.materials.at(0).friction, 0.25);
  EXPECT_EQ(s.contact.normal, sim::NormalModel::hertz_brilliantov);
  EXPECT_EQ(s.contact.rolling, sim::RollingModel::epsd);
  EXPECT_EQ(s.time_step.fixed_s, 1e-6);
  expect_round_trip(s, dir.path);
}

TEST(TwinSceneSpec, StoredValuesKeepTwelveSignificantDigits) {
  EXPECT_EQ(twin::stored_value(30.0 * 1e-6), 3e-05);  // 2.9999999999999997e-05 is stored as 3e-05
  EXPECT_EQ(twin::stored_value(1.0 / 3.0), 0.333333333333);
  EXPECT_EQ(twin::stored_value(-2.5e-7), -2.5e-7);
  const twin::TwinBed b = bed(db::PsdKind::gaussian);
  const sim::SceneSpec s = twin::settle_scene(b, twin::TwinOptions{});
  EXPECT_EQ(s.materials[0].youngs_modulus_pa, twin::stored_value(b.youngs_modulus_pa));
  EXPECT_EQ(s.container.diameter_m, twin::stored_value(b.diameter_m));
}

TEST(TwinSceneSpec, AVibrationWithoutAMovingAxisIsRefusedNamingTheVibration) {
  const twin::TwinBed b = bed(db::PsdKind::mono);
  try {
    (void)twin::vibrate_scene(b, twin::TwinOptions{}, "/tmp", "x.ckpt", {});
    FAIL() << "no axes accepted";
  } catch (const twin::TwinError& e) {
    EXPECT_EQ(e.subject(), twin::Subject::vibration);
  }
  try {
    (void)twin::vibrate_scene(b, twin::TwinOptions{}, "/tmp", "x.ckpt", {{'z', 1e-4, 0.0, 0.0}});
    FAIL() << "0 Hz accepted";
  } catch (const twin::TwinError& e) {
    EXPECT_EQ(e.subject(), twin::Subject::vibration);
    EXPECT_NE(e.message().find("frequency > 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigtwin::test
