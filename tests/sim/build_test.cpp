// Scene -> engine and the stage runner (sim/build.hpp): random insertion as peers/gen_init.py
// (no overlaps, inside the container, reproducible), explicit particles, data files; a short
// settle run end to end with its outputs read back; the elastic Hertz collision scene rebounds.
#include "rigtwin/sim/build.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/dump_file.hpp"
#include "test_data.hpp"

namespace rigtwin::sim {
namespace {

using test::cData;
using test::cExamples;

std::string scene_text(int count, const std::string& extra = "") {
  return R"(
[scene]
name = "small settle"
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
restitution = 0.5
friction = 0.3
rolling_friction = 0.015
[time_step]
fixed_s = 2e-6
[container]
diameter_m = 3e-3
height_m = 10e-3
[particles]
count = )" + std::to_string(count) + R"(
[particles.psd]
kind = "mono"
diameter_m = 300e-6
[insertion]
method = "random"
seed = 11
solid_fraction = 0.2
[[stages]]
kind = "settle"
max_time_s = 0.04
kinetic_energy_below_j = 1e-12
check_interval_s = 2e-3
[measure]
slab_heights_m = [0.6e-3, 1.2e-3]
slab_thickness_m = 0.6e-3
[output]
dump_interval_s = 0.02
final_state_csv = true
)" + extra;
}

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() / ("rigtwin-build-" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(BuildScene, RandomInsertionIsNonOverlappingInsideAndReproducible) {
  const SceneSpec s = parse_scene(scene_text(500), "t.toml", cData);
  const BuiltScene a = build_scene(s);
  const BuiltScene b = build_scene(s);
  ASSERT_EQ(a.particles.size(), 500u);
  const auto pos = a.particles.positions();
  const auto r = a.particles.radii();
  const double rc = 1.5e-3;
  double vsolid = 0.0, ztop = 0.0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    EXPECT_LE(std::hypot(pos[i].x, pos[i].y) + r[i], rc - 0.05 * 300e-6 + 1e-15);
    EXPECT_GE(pos[i].z - r[i], 0.05 * 300e-6 - 1e-15);
    for (std::size_t j = i + 1; j < pos.size(); ++j) EXPECT_GE(norm(pos[i] - pos[j]), r[i] + r[j]) << i << " " << j;
    EXPECT_EQ(pos[i], b.particles.positions()[i]);
    vsolid += 4.0 / 3.0 * std::numbers::pi * r[i] * r[i] * r[i];
    ztop = std::max(ztop, pos[i].z + r[i]);
  }
  // The insertion region is filled to the requested solid fraction (gen_init.py's rule).
  const double rin = rc - 0.05 * 300e-6;
  EXPECT_NEAR(vsolid / (std::numbers::pi * rin * rin * ztop), 0.20, 0.015);
  EXPECT_NEAR(a.mean_diameter_m, 300e-6, 1e-16);  // a mean of 500 equal values
  EXPECT_EQ(a.config.walls.size(), 2u);  // side and floor, no lid
}

TEST(BuildScene, TooDenseInsertionFailsClearly) {
  std::string t = scene_text(200);
  t.replace(t.find("solid_fraction = 0.2"), 20, "solid_fraction = 0.5\nmax_attempts = 5");
  const SceneSpec s = parse_scene(t, "t.toml", cData);
  try {
    (void)build_scene(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "insertion");
    EXPECT_NE(std::string(e.what()).find("lower insertion.solid_fraction"), std::string::npos);
  }
}

TEST(BuildScene, DataFileInsertionReadsThePeerFile) {
  std::string t = scene_text(1);
  t.replace(t.find("method = \"random\"\nseed = 11\nsolid_fraction = 0.2"), 48,
            "method = \"data_file\"\npath = \"gauss_n1500_dc4p5mm.data\"");
  const SceneSpec s = parse_scene(t, "t.toml", cData);
  const BuiltScene b = build_scene(s);
  ASSERT_EQ(b.particles.size(), 1500u);
  EXPECT_EQ(b.particles.ids()[0], 1);
  EXPECT_DOUBLE_EQ(b.particles.radii()[0], 0.5 * 0.000296285976);
  EXPECT_NEAR(b.particles.masses()[0], 7980.0 * std::numbers::pi / 6.0 * std::pow(0.000296285976, 3), 1e-22);
}

TEST(RunScene, SmallSettleEndToEnd) {
  const SceneSpec s = parse_scene(scene_text(300), "t.toml", cData);
  TempDir out;
  const RunReport r = run_scene(s, RunOptions{out.path, 1});
  EXPECT_EQ(r.particles, 300u);
  EXPECT_EQ(r.particles_lost, 0u);
  EXPECT_GT(r.steps, 0);
  EXPECT_DOUBLE_EQ(r.dt_s, 2e-6);
  EXPECT_NEAR(r.simulated_time_s, static_cast<double>(r.steps) * 2e-6, 1e-12);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_LT(r.max_overlap_over_radius, 0.05);
  // Settled: low kinetic energy, a coordinated bed, a random packing in the bed.
  EXPECT_LT(r.kinetic_energy_j, 1e-8);
  EXPECT_GT(r.measurements.coordination_number, 2.0);
  ASSERT_EQ(r.measurements.slabs.size(), 2u);
  EXPECT_GT(r.measurements.slabs[0].packing_fraction, 0.45);
  EXPECT_LT(r.measurements.slabs[0].packing_fraction, 0.70);
  ASSERT_TRUE(r.measurements.bulk.has_value());
  EXPECT_GT(r.measurements.bulk->packing_density, 0.35);
  EXPECT_LT(r.measurements.bulk->packing_density, 0.66);
  // The dump's last frame measured again gives the reported peer value.
  const DumpFrame f = read_last_dump_frame(out.path / "dump.lammpstrj");
  ASSERT_EQ(f.size(), 300u);
  const PeerRegionResult p = peer_packing_fraction({f.x_m, f.y_m, f.z_m, f.radius_m}, 1.5e-3, 0.0, 300e-6);
  ASSERT_TRUE(r.measurements.peer.has_value());
  if (std::isfinite(p.packing_fraction)) {
    EXPECT_NEAR(p.packing_fraction, r.measurements.peer->packing_fraction, 1e-12);
  }
  for (const char* name : {"series.csv", "particles_final.vtp", "container_final.vtp", "particles.pvd", "container.pvd", "particles_final.csv"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out.path / name)) << name;
  }
  std::ifstream series(out.path / "series.csv");
  std::string header;
  std::getline(series, header);
  EXPECT_EQ(header.rfind("t_s,stage,kinetic_energy_j", 0), 0u);
}

TEST(RunScene, ElasticHertzCollisionSceneRebounds) {
  // Two equal spheres, e = 1, head on at 0.5 m/s each (examples/scenes/hertz_collision.toml):
  // after the contact they separate with the same speed (kinetic energy recovered).
  const SceneSpec s = load_scene(cExamples / "hertz_collision.toml");
  const RunReport r = run_scene(s, RunOptions{});
  EXPECT_EQ(r.particles, 2u);
  const double m = 7980.0 * std::numbers::pi / 6.0 * std::pow(300e-6, 3);
  EXPECT_NEAR(r.kinetic_energy_j / (2 * 0.5 * m * 0.25), 1.0, 1e-6);
  EXPECT_EQ(r.measurements.coordination_number, 0.0);  // apart again
}

}  // namespace
}  // namespace rigtwin::sim
