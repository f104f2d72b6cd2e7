// Invariants of the engine: free fall against x0 + v0 t + g t^2/2 at three step sizes (Jolt's
// analytic test), Newton's third law, i <-> j swap, thread-count independence (bitwise, Box2D's
// determinism test), a bit-for-bit restart, bounded energy, and the clear error on a too-large
// time step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "engine_test_util.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::sim {
namespace {

using test::cR;

TEST(EngineInvariants, FreeFallIsExactAtThreeStepSizes) {
  const Vec3 x0{1e-3, -2e-3, 0.05}, v0{0.1, 0.0, 0.3}, g{0, 0, -9.81};
  for (double dt : {1e-4, 1e-5, 1e-6}) {
    EngineConfig cfg = test::bare_config(test::peer_material(), dt);
    cfg.gravity_m_s2 = g;
    ParticleStore s;
    s.add(test::sphere(1, x0, v0));
    Simulation sim(cfg, std::move(s));
    const auto n = static_cast<std::int64_t>(std::llround(0.1 / dt));
    sim.step(n);
    const double t = sim.time_s();
    EXPECT_NEAR(t, 0.1, 1e-12);
    const Vec3 expect = x0 + t * v0 + (0.5 * t * t) * g;
    const Vec3 got = sim.particles().positions()[0];
    EXPECT_NEAR(got.x, expect.x, 1e-12);
    EXPECT_NEAR(got.z, expect.z, 1e-11) << "dt = " << dt;
    EXPECT_NEAR(sim.particles().velocities()[0].z, v0.z + t * g.z, 1e-11) << "dt = " << dt;
  }
}

// Two spheres in an oblique, spinning contact with friction and rolling resistance.
ParticleStore pair_store(bool inSwapped) {
  ParticleInit a = test::sphere(1, {0, 0, 0}, {0.1, 0.02, -0.03});
  a.angular_velocity_rad_s = {5, -3, 2};
  ParticleInit b = test::sphere(2, {1.7 * cR, 0.2 * cR, 0.1 * cR}, {-0.05, 0.01, 0.04}, 0.8 * cR);
  b.angular_velocity_rad_s = {-1, 4, 7};
  ParticleStore s;
  if (inSwapped) {
    s.add(b);
    s.add(a);
  } else {
    s.add(a);
    s.add(b);
  }
  return s;
}

EngineConfig full_model_config(double inDt) {
  EngineConfig cfg = test::bare_config(test::peer_material(), inDt);
  cfg.model.tangential = TangentialModel::mindlin_history;
  cfg.model.rolling = RollingModel::cdt;
  return cfg;
}

TEST(EngineInvariants, NewtonsThirdLawAndSwapSymmetry) {
  for (RollingModel rolling : {RollingModel::cdt, RollingModel::epsd}) {
    EngineConfig cfg = full_model_config(1e-7);
    cfg.model.rolling = rolling;
    Simulation sim(cfg, pair_store(false));
    Simulation swapped(cfg, pair_store(true));
    for (int k = 0; k < 20; ++k) {
      const auto f = sim.particles().forces();
      ASSERT_GT(norm(f[0]), 0.0);
      // Third law, exactly: j receives -F_i.
      EXPECT_EQ(f[0].x, -f[1].x);
      EXPECT_EQ(f[0].y, -f[1].y);
      EXPECT_EQ(f[0].z, -f[1].z);
      // i <-> j swap: the same bits per particle id.
      const auto fs = swapped.particles().forces();
      const auto ts = swapped.particles().torques();
      const auto t = sim.particles().torques();
      EXPECT_TRUE(fs[1] == f[0] && fs[0] == f[1]);
      EXPECT_TRUE(ts[1] == t[0] && ts[0] == t[1]);
      sim.step(1);
      swapped.step(1);
    }
  }
}

std::map<std::int64_t, Vec3> positions_by_id(const Simulation& inSim) {
  std::map<std::int64_t, Vec3> out;
  for (std::size_t i = 0; i < inSim.particles().size(); ++i) out[inSim.particles().ids()[i]] = inSim.particles().positions()[i];
  return out;
}

EngineConfig bed_config() {
  EngineConfig cfg = full_model_config(2e-6);
  cfg.gravity_m_s2 = {0, 0, -9.81};
  add_cylinder_container(cfg, 2e-3, 0.0, std::nullopt);
  cfg.reorder_every_steps = 150;  // exercise re-sorting with history carried over
  return cfg;
}

TEST(EngineDeterminism, OneTwoAndThreeThreadsGiveTheSameBits) {
  EngineConfig cfg = bed_config();
  ParticleStore bed = test::random_bed(800, 2e-3, 3.2e-3, 7);
  Simulation one(cfg, bed);
  one.step(6000);
  ASSERT_GT(one.contact_count(), 100u);
  const auto a = positions_by_id(one);
  // 2 threads: one block per core; 3: more blocks than cores on the CI machine, and a block
  // boundary in another place (pair_kernel.hpp "Threads").
  for (const int threads : {2, 3}) {
    cfg.threads = threads;
    Simulation many(cfg, bed);
    many.step(6000);
    const auto b = positions_by_id(many);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [id, x] : a) {
      ASSERT_EQ(std::memcmp(&x, &b.at(id), sizeof(Vec3)), 0) << "particle " << id << ", " << threads << " threads";
    }
  }
}

TEST(EngineDeterminism, RestartContinuesBitForBit) {
  EngineConfig cfg = bed_config();
  ParticleStore bed = test::random_bed(500, 2e-3, 2.2e-3, 11);
  Simulation full(cfg, bed);
  full.step(12000);
  Simulation first(cfg, bed);
  first.step(6000);  // the bed has landed: live contact history to carry
  // What a checkpoint keeps: the particle store (with F and T), time, step, contact history.
  ParticleStore saved = first.particles();
  Simulation resumed(cfg, std::move(saved), true);
  resumed.restore(first.time_s(), first.step_count(), first.contacts());
  ASSERT_GT(first.contacts().size(), 50u);
  resumed.step(6000);
  EXPECT_EQ(resumed.step_count(), full.step_count());
  const auto a = positions_by_id(full), b = positions_by_id(resumed);
  for (const auto& [id, x] : a) {
    ASSERT_EQ(std::memcmp(&x, &b.at(id), sizeof(Vec3)), 0) << "particle " << id;
  }
}

TEST(EngineStability, EnergyStaysBoundedWhileSettling) {
  EngineConfig cfg = bed_config();
  ParticleStore bed = test::random_bed(400, 2e-3, 6e-3, 3);
  double pe0 = 0.0;
  for (std::size_t i = 0; i < bed.size(); ++i) pe0 += bed.masses()[i] * 9.81 * bed.positions()[i].z;
  Simulation sim(cfg, std::move(bed));
  for (int k = 0; k < 20; ++k) {
    sim.step(200);
    double pe = 0.0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i) pe += sim.particles().masses()[i] * 9.81 * sim.particles().positions()[i].z;
    // Dissipative contacts: kinetic + potential never exceeds the initial potential energy.
    EXPECT_LE(sim.kinetic_energy().total_j() + pe, pe0 * (1.0 + 1e-6)) << "t = " << sim.time_s();
  }
  EXPECT_EQ(sim.particles_lost(), 0u);
}

TEST(EngineStability, TooLargeTimeStepStopsWithClearError) {
  EngineConfig cfg = bed_config();
  cfg.dt.fixed_s = 2e-4;  // ~20 Rayleigh times
  ParticleStore bed = test::random_bed(300, 2e-3, 5e-3, 5);
  Simulation sim(cfg, std::move(bed));
  try {
    sim.step(20000);
    FAIL() << "a time step of 20 Rayleigh times must not run silently";
  } catch (const InstabilityError& e) {
    EXPECT_GT(e.step(), 0);
    EXPECT_LT(e.suggested_dt_s(), 2e-5);
    const std::string what = e.what();
    EXPECT_NE(what.find("at step " + std::to_string(e.step())), std::string::npos) << what;
    EXPECT_NE(what.find("suggested time step"), std::string::npos) << what;
  }
}

TEST(EngineConfigErrors, BadInputNamesTheField) {
  EngineConfig cfg = bed_config();
  cfg.materials[0].restitution = 1.5;
  ParticleStore s;
  s.add(test::sphere(1, {0, 0, 1e-3}, {}));
  try {
    Simulation sim(cfg, s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "materials[0].restitution");
  }
  cfg = bed_config();
  s.add(test::sphere(1, {0, 0, 2e-3}, {}));
  EXPECT_THROW(Simulation(cfg, s), InputError);  // duplicate id
}

TEST(EngineTimeStep, AutomaticStepUsesRayleighAndSaysWhy) {
  EngineConfig cfg = bed_config();
  cfg.dt.fixed_s = 0.0;
  ParticleStore s;
  s.add(test::sphere(1, {0, 0, 1e-3}, {}));
  Simulation sim(cfg, std::move(s));
  // peers/README: T_R = 1.04e-5 s for d = 300 um, Y = 5e7 Pa, so 0.2 t_R = 2.08e-6 s; the Hertz
  // time at 1 m/s (2.56e-5 s) / 30 = 8.5e-7 s is smaller and wins.
  EXPECT_LT(sim.dt_s(), 0.2 * 1.04e-5);
  EXPECT_NEAR(sim.dt_s(), 8.53e-7, 0.01 * 8.53e-7);
  EXPECT_NE(sim.dt_reason().find("contact-time limit"), std::string::npos) << sim.dt_reason();
  EXPECT_NE(sim.dt_reason().find("t_R"), std::string::npos) << sim.dt_reason();
}

}  // namespace
}  // namespace rigtwin::sim
