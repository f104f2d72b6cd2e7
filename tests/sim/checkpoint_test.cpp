// Checkpoints (sim/checkpoint.hpp): round trip, refusal of corrupt / foreign files, and the
// bit-for-bit restart: 2N steps in one go equal N steps + checkpoint file + N steps, bitwise.
#include "rigtwin/sim/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"

namespace rigtwin::sim {
namespace {

// 400 spheres poured into a 3 mm cylinder: after 6000 steps they are colliding with each
// other and the floor, so the contact history (tangential springs, rolling) is live.
const char* cScene = R"(
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
restitution = 0.5
friction = 0.3
rolling_friction = 0.015
[contact]
rolling = "cdt"
[time_step]
fixed_s = 2e-6
[engine]
reorder_every_steps = 700
[container]
diameter_m = 3e-3
height_m = 10e-3
[particles]
count = 400
[particles.psd]
kind = "gaussian"
mean_m = 300e-6
std_m = 30e-6
[insertion]
method = "random"
seed = 3
solid_fraction = 0.2
[[stages]]
kind = "settle"
max_time_s = 0.01
)";

struct TempFile {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("rigtwin-ckpt-" + std::to_string(::getpid()) + ".bin");
  ~TempFile() { std::filesystem::remove(path); }
};

std::map<std::int64_t, std::array<Vec3, 3>> state_by_id(const Simulation& s) {
  std::map<std::int64_t, std::array<Vec3, 3>> m;
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) m[p.ids()[i]] = {p.positions()[i], p.velocities()[i], p.angular_velocities()[i]};
  return m;
}

bool bitwise_equal(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

/// 2n steps in one go against n + checkpoint file + n, bitwise, for the scene `text`.
void expect_restart_bitwise(const std::string& text) {
  const SceneSpec scene = parse_scene(text, "ckpt.toml", ".");
  const std::int64_t n = 6000;  // 12 ms: the lowest particles have landed and collide
  BuiltScene b1 = build_scene(scene);
  BuiltScene b2 = build_scene(scene);
  Simulation whole(b1.config, std::move(b1.particles));
  whole.step(2 * n);

  Simulation first(b2.config, std::move(b2.particles));
  first.step(n);
  ASSERT_GT(first.contact_count(), 0u) << "the test needs live contacts at the checkpoint";
  TempFile f;
  write_checkpoint(f.path, make_checkpoint(first, "ckpt", "settle"));
  const Checkpoint c = read_checkpoint(f.path);
  EXPECT_EQ(c.step, n);
  EXPECT_EQ(c.time_s, first.time_s());
  EXPECT_EQ(c.contacts.size(), first.contacts().size());
  Simulation resumed = resume(c, b2.config);
  resumed.step(n);

  EXPECT_EQ(resumed.step_count(), whole.step_count());
  EXPECT_EQ(resumed.time_s(), whole.time_s());
  const auto a = state_by_id(whole);
  const auto r = state_by_id(resumed);
  ASSERT_EQ(a.size(), r.size());
  std::size_t differ = 0;
  for (const auto& [id, s] : a) {
    const auto& t = r.at(id);
    for (int k = 0; k < 3; ++k) differ += bitwise_equal(s[static_cast<std::size_t>(k)], t[static_cast<std::size_t>(k)]) ? 0 : 1;
  }
  EXPECT_EQ(differ, 0u) << "of " << 3 * a.size() << " vectors differ after the restart";
}

TEST(Checkpoint, RestartContinuesBitForBit) { expect_restart_bitwise(cScene); }

// JKR bonds carry their last contact radius (the Newton's warm start, checkpoint version 3): a
// restart that started the Newton cold would differ in the last bits of the bonded forces.
TEST(Checkpoint, RestartWithJkrBondsContinuesBitForBit) {
  std::string text = cScene;
  const std::string friction = "friction = 0.3\n";
  text.insert(text.find(friction) + friction.size(), "surface_energy_j_m2 = 0.02\n");
  text.insert(text.find("[contact]\n") + 10, "adhesion = \"jkr\"\n");
  expect_restart_bitwise(text);
}

TEST(Checkpoint, RoundTripKeepsEverything) {
  const SceneSpec scene = parse_scene(cScene, "ckpt.toml", ".");
  BuiltScene b = build_scene(scene);
  Simulation sim(b.config, std::move(b.particles));
  sim.step(1200);
  Checkpoint c = make_checkpoint(sim, "name", "stage");
  c.rng_state = "1 2 3";
  TempFile f;
  write_checkpoint(f.path, c);
  const Checkpoint d = read_checkpoint(f.path);
  EXPECT_EQ(d.scene_name, "name");
  EXPECT_EQ(d.stage_name, "stage");
  EXPECT_EQ(d.rng_state, "1 2 3");
  EXPECT_EQ(d.dt_s, sim.dt_s());
  ASSERT_EQ(d.particles.size(), sim.particles().size());
  for (std::size_t i = 0; i < d.particles.size(); ++i) {
    EXPECT_EQ(d.particles.masses()[i], sim.particles().masses()[i]);
    EXPECT_EQ(d.particles.ids()[i], sim.particles().ids()[i]);
    EXPECT_TRUE(bitwise_equal(d.particles.forces()[i], sim.particles().forces()[i]));
  }
  ASSERT_EQ(d.contacts.size(), c.contacts.size());
  for (std::size_t k = 0; k < d.contacts.size(); ++k) {
    EXPECT_EQ(d.contacts[k].id_i, c.contacts[k].id_i);
    EXPECT_TRUE(bitwise_equal(d.contacts[k].tangential_m, c.contacts[k].tangential_m));
  }
}

TEST(Checkpoint, RefusesCorruptTruncatedAndForeignFiles) {
  const SceneSpec scene = parse_scene(cScene, "ckpt.toml", ".");
  BuiltScene b = build_scene(scene);
  Simulation sim(b.config, std::move(b.particles));
  TempFile f;
  write_checkpoint(f.path, make_checkpoint(sim, "s", "t"));
  std::string bytes;
  {
    std::ifstream in(f.path, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    bytes = all.str();
  }
  auto expect_refused = [&](const std::string& content, const std::string& why) {
    {
      std::ofstream out(f.path, std::ios::binary | std::ios::trunc);
      out.write(content.data(), static_cast<std::streamsize>(content.size()));
    }
    try {
      (void)read_checkpoint(f.path);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
  expect_refused(flipped, "checksum");
  expect_refused(bytes.substr(0, bytes.size() - 100), "checksum");
  std::string version = bytes;
  version[8] = 9;
  expect_refused(version, "version 9");
  expect_refused("not a checkpoint at all", "bad magic");
}

}  // namespace
}  // namespace rigtwin::sim
