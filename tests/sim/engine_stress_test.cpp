// Stability under stress (issue 6, CTest label "stress"; `ctest --preset stress`). Each test
// drives the engine outside the comfortable range and checks that it either stays within its
// accuracy envelope or stops with the clear InstabilityError (step and suggested time step
// named) — never NaN, never a silently exploded bed, never a particle through a wall.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <unistd.h>

#include "engine_test_util.hpp"
#include "rigtwin/sim/checkpoint.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {
namespace {

using test::cR;

EngineConfig bed_config(double inRc, std::optional<double> inLid = std::nullopt) {
  EngineConfig cfg = test::bare_config(test::peer_material(), 0.0);
  cfg.model.tangential = TangentialModel::mindlin_history;
  cfg.model.rolling = RollingModel::cdt;
  cfg.gravity_m_s2 = {0, 0, -9.81};
  cfg.skin_m = 60e-6;
  add_cylinder_container(cfg, inRc, 0.0, inLid);
  return cfg;
}

bool all_finite(const Simulation& inSim) {
  for (const auto& x : inSim.particles().positions()) {
    if (!(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z))) return false;
  }
  for (const auto& v : inSim.particles().velocities()) {
    if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) return false;
  }
  return true;
}

double mean_height(const Simulation& inSim) {
  double z = 0.0;
  for (const auto& x : inSim.particles().positions()) z += x.z;
  return z / static_cast<double>(inSim.particles().size());
}

std::map<std::int64_t, Vec3> positions_by_id(const Simulation& inSim) {
  std::map<std::int64_t, Vec3> out;
  const auto& p = inSim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) out[p.ids()[i]] = p.positions()[i];
  return out;
}

// Time step from 0.05 to 1.5 Rayleigh times (t_R = 1.04e-5 s for the peer material): a settle
// of the same 0.06 s each. A run that finishes must be finite, keep every particle, and put the
// bed's mean height within 3 % of the 0.05 t_R reference; a run that does not must stop with
// InstabilityError naming the step and a smaller suggested step.
TEST(StressTimeStep, SweepFromTwentiethToOneAndAHalfRayleighTimes) {
  const double rc = 1.5e-3;
  const double tr = rayleigh_time(cR, test::cRho, test::cY, test::cNu);
  const ParticleStore bed = test::random_bed(400, rc, 6e-3, 21);
  double reference_z = 0.0;
  int finished = 0, stopped = 0;
  for (const double frac : {0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5}) {
    EngineConfig cfg = bed_config(rc);
    cfg.dt.fixed_s = frac * tr;
    const auto steps = static_cast<std::int64_t>(std::ceil(0.06 / cfg.dt.fixed_s));
    try {
      Simulation sim(cfg, bed);
      sim.step(steps);
      ASSERT_TRUE(all_finite(sim)) << frac << " t_R finished with non-finite state";
      EXPECT_EQ(sim.particles_lost(), 0u) << frac << " t_R";
      EXPECT_LE(sim.max_overlap_ratio(), cfg.stability.max_overlap_ratio) << frac << " t_R";
      const double z = mean_height(sim);
      if (frac == 0.05) reference_z = z;
      EXPECT_NEAR(z, reference_z, 0.03 * reference_z) << frac << " t_R: the settled bed is outside the envelope";
      ++finished;
    } catch (const InstabilityError& e) {
      std::cout << frac << " t_R: " << e.what() << "\n";
      EXPECT_GE(frac, 0.3) << "unstable at " << frac << " t_R: " << e.what();
      EXPECT_NE(std::string(e.what()).find("suggested time step"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("at step"), std::string::npos) << e.what();
      EXPECT_GT(e.step(), 0);
      EXPECT_LT(e.suggested_dt_s(), cfg.dt.fixed_s);
      ++stopped;
    }
  }
  EXPECT_GE(finished, 3);  // 0.05, 0.1, 0.2 t_R at least
  std::cout << "time-step sweep: " << finished << " runs within the envelope, " << stopped
            << " stopped with InstabilityError\n";
  RecordProperty("finished", finished);
  RecordProperty("stopped_with_error", stopped);
}

// Gamma = 20 in three axes with phase offsets (0, 120, 240 degrees), 1e5 steps, closed container:
// no particle lost or through a wall at any check, energy bounded by the kinetic energy the bed
// would have at the container's peak speed (times a margin for the collisions' focusing).
TEST(StressVibration, GammaTwentyThreeAxesHundredThousandSteps) {
  const double rc = 1.5e-3, lid = 6e-3;
  EngineConfig cfg = bed_config(rc, lid);
  cfg.dt.fixed_s = 2e-6;
  const double f = 60.0, w = 2.0 * std::numbers::pi * f;
  const double amp = 20.0 * 9.81 / (w * w);
  for (int a = 0; a < 3; ++a) {
    cfg.motion.axes[static_cast<std::size_t>(a)] = SineMotion{amp, f, 2.0 * std::numbers::pi * a / 3.0, 0.0, 0.01};
  }
  Simulation sim(cfg, test::random_bed(300, rc, 5e-3, 5));
  const double mass = sim.particles().total_mass();
  const double vmax = std::sqrt(3.0) * w * amp;
  const double bound = 10.0 * 0.5 * mass * (2.0 * vmax) * (2.0 * vmax);
  double ke_max = 0.0;
  for (int chunk = 0; chunk < 100; ++chunk) {
    sim.step(1000);
    ASSERT_EQ(sim.particles_lost(), 0u) << "after " << sim.step_count() << " steps";
    // No tunnelling: every centre inside the moving container (side wall, floor and lid).
    const auto walls = sim.walls();
    const Vec3 d = walls.front().displacement_m;
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      const Vec3 x = sim.particles().positions()[i] - d;
      ASSERT_LT(std::hypot(x.x, x.y), rc) << "particle outside the side wall at step " << sim.step_count();
      ASSERT_GT(x.z, 0.0) << "particle under the floor at step " << sim.step_count();
      ASSERT_LT(x.z, lid) << "particle over the lid at step " << sim.step_count();
    }
    ke_max = std::max(ke_max, sim.kinetic_energy().total_j());
  }
  EXPECT_TRUE(all_finite(sim));
  EXPECT_LT(ke_max, bound);
  EXPECT_LT(sim.max_overlap_ratio(), 0.2);
}

// Young's modulus from 1e6 to 2e11 Pa with the automatic time step: the head-on restitution of
// the speed-independent Hertz-Mindlin damping stays e = 0.5 (peers/README measured 0.507 at
// 0.5 m/s on a 5e7 Pa pair) within 2 %, the same at every modulus within 1.5 % (what is left is
// the time discretisation: the automatic dt is 0.2 t_R or t_H(1 m/s)/30, whichever is smaller,
// so a 0.5 m/s contact takes 20 to 40 steps), and a small bed settles without an instability at
// each.
TEST(StressStiffness, YoungsModulusSixDecadesWithAutomaticStep) {
  std::vector<double> es;
  for (const double y : {1e6, 1e7, 1e8, 1e9, 1e10, 2e11}) {
    MaterialProps m = test::peer_material();
    m.youngs_modulus_pa = y;
    EngineConfig cfg = test::bare_config(m, 0.0);
    ParticleStore two;
    const double v = 0.5;
    two.add(test::sphere(1, {0, 0, 0}, {0.5 * v, 0, 0}));
    two.add(test::sphere(2, {2.0 * cR + 1e-6, 0, 0}, {-0.5 * v, 0, 0}));
    Simulation sim(cfg, std::move(two));
    const double tc = hertz_contact_time(0.5 * test::sphere_mass(), 0.5 * cR, y / (2.0 * (1.0 - test::cNu * test::cNu)), v);
    sim.step(static_cast<std::int64_t>(std::ceil((2e-6 + 3.0 * tc) / sim.dt_s())));
    const auto& p = sim.particles();
    const double vrel = std::abs(p.velocities()[1].x - p.velocities()[0].x);
    es.push_back(vrel / v);
    EXPECT_NEAR(vrel / v, 0.5, 0.01) << "Y = " << y << " Pa, dt = " << sim.dt_s() << " s";

    EngineConfig bed = bed_config(1.2e-3);
    bed.materials = bed.wall_materials = {m};
    Simulation settle(bed, test::random_bed(150, 1.2e-3, 3e-3, 8));
    EXPECT_NO_THROW(settle.step(4000)) << "Y = " << y;
    EXPECT_TRUE(all_finite(settle));
    EXPECT_EQ(settle.particles_lost(), 0u);
  }
  for (double e : es) EXPECT_NEAR(e, es.front(), 0.015 * es.front());
}

// Size ratio 5 in one bed (r from 30 to 150 um), automatic step from the smallest sphere.
TEST(StressPolydisperse, SizeRatioFiveSettles) {
  const double rc = 1.5e-3;
  std::mt19937_64 rng(55);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleStore bed;
  std::vector<std::pair<Vec3, double>> placed;
  while (placed.size() < 500) {
    const double r = (u(rng) < 0.5 ? 30e-6 : 150e-6) * (1.0 + 0.01 * u(rng));
    const double rr = (rc - r - 5e-6) * std::sqrt(u(rng)), th = 2.0 * std::numbers::pi * u(rng);
    const Vec3 x{rr * std::cos(th), rr * std::sin(th), r + 5e-6 + (8e-3 - 2.0 * r) * u(rng)};
    bool ok = true;
    for (const auto& [q, rq] : placed) ok = ok && norm2(q - x) >= (r + rq) * (r + rq);
    if (!ok) continue;
    placed.push_back({x, r});
    bed.add(test::sphere(static_cast<std::int64_t>(placed.size()), x, {}, r));
  }
  EngineConfig cfg = bed_config(rc);
  cfg.skin_m = 0.0;  // 0.2 of the smallest diameter
  Simulation sim(cfg, std::move(bed));
  const double pe0 = mean_height(sim);
  sim.step(static_cast<std::int64_t>(0.05 / sim.dt_s()));
  EXPECT_TRUE(all_finite(sim));
  EXPECT_EQ(sim.particles_lost(), 0u);
  EXPECT_LT(sim.max_overlap_ratio(), 0.2);
  EXPECT_LT(mean_height(sim), pe0);  // it fell
  RecordProperty("dt_s", std::to_string(sim.dt_s()));
}

// JKR and van der Waals together at d = 10 um (Bond number >> 1): particles thrown at each
// other stick into clusters, and nothing blows up.
TEST(StressAdhesion, JkrAndVdwAtTenMicrons) {
  MaterialProps m = test::peer_material();
  m.surface_energy_j_m2 = 0.05;
  EngineConfig cfg = test::bare_config(m, 0.0);
  cfg.model.tangential = TangentialModel::mindlin_history;
  cfg.model.rolling = RollingModel::cdt;
  cfg.model.adhesion = AdhesionModel::jkr_vdw;
  cfg.gravity_m_s2 = {0, 0, -9.81};
  const double r = 5e-6, rc = 100e-6;
  add_cylinder_container(cfg, rc, 0.0, 400e-6);
  std::mt19937_64 rng(10);
  std::normal_distribution<double> g(0.0, 0.05);
  ParticleStore bed = test::random_bed(200, rc, 300e-6, 10, r);
  ParticleStore moving;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    moving.add(test::sphere(bed.ids()[i], bed.positions()[i], {g(rng), g(rng), g(rng)}, r));
  }
  Simulation sim(cfg, std::move(moving));
  ASSERT_TRUE(sim.physics_terms()[4].active);
  EXPECT_NO_THROW(sim.step(20000));
  EXPECT_TRUE(all_finite(sim));
  EXPECT_EQ(sim.particles_lost(), 0u);
  EXPECT_LT(sim.max_overlap_ratio(), 0.2);
  EXPECT_GT(sim.contact_count(), 20u) << "adhesive contacts should have formed";
}

// 1e6 steps of a small bed: the particle set does not change, the state stays finite, the
// energy stays below the initial potential energy, and the bed ends at rest.
TEST(StressLongRun, MillionStepsSmallBed) {
  const double rc = 0.6e-3;
  EngineConfig cfg = bed_config(rc);
  cfg.dt.fixed_s = 2e-6;
  Simulation sim(cfg, test::random_bed(60, rc, 3e-3, 77));
  std::vector<std::int64_t> ids0(sim.particles().ids().begin(), sim.particles().ids().end());
  std::sort(ids0.begin(), ids0.end());
  const double pe0 = sim.particles().total_mass() * 9.81 * mean_height(sim);
  for (int chunk = 0; chunk < 10; ++chunk) {
    sim.step(100000);
    ASSERT_TRUE(all_finite(sim)) << "step " << sim.step_count();
    ASSERT_LT(sim.kinetic_energy().total_j(), pe0) << "step " << sim.step_count();
  }
  std::vector<std::int64_t> ids(sim.particles().ids().begin(), sim.particles().ids().end());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, ids0);
  EXPECT_EQ(sim.step_count(), 1000000);
  EXPECT_EQ(sim.particles_lost(), 0u);
  EXPECT_LT(sim.kinetic_energy().total_j(), 1e-12);
}

// A bigger shaken bed: 1, 2 and 3 threads give the same bits, and a restart from a checkpoint
// file on disk continues bit-for-bit.
TEST(StressDeterminism, ThreadsAndRestartOnAShakenBed) {
  const double rc = 2.4e-3;
  EngineConfig cfg = bed_config(rc, 10e-3);
  cfg.dt.fixed_s = 2e-6;
  cfg.reorder_every_steps = 700;
  for (int a = 0; a < 3; ++a) cfg.motion.axes[static_cast<std::size_t>(a)] = SineMotion{0.1e-3, 40.0, 1.0 * a, 0.0, 0.005};
  const ParticleStore bed = test::random_bed(3000, rc, 9e-3, 31);
  Simulation one(cfg, bed);
  one.step(6000);
  const Checkpoint ck = make_checkpoint(one, "stress", "half");
  const auto path = std::filesystem::temp_directory_path() / ("rigtwin_stress_" + std::to_string(::getpid()) + ".ckpt");
  write_checkpoint(path, ck);
  one.step(6000);
  const auto ref = positions_by_id(one);
  ASSERT_GT(one.contact_count(), 1000u);

  Simulation resumed = resume(read_checkpoint(path), cfg);
  std::filesystem::remove(path);
  resumed.step(6000);
  for (const auto& [id, x] : positions_by_id(resumed)) {
    ASSERT_EQ(std::memcmp(&x, &ref.at(id), sizeof(Vec3)), 0) << "restart: particle " << id;
  }
  for (const int threads : {2, 3}) {
    cfg.threads = threads;
    Simulation many(cfg, bed);
    many.step(12000);
    for (const auto& [id, x] : positions_by_id(many)) {
      ASSERT_EQ(std::memcmp(&x, &ref.at(id), sizeof(Vec3)), 0) << threads << " threads: particle " << id;
    }
  }
}

}  // namespace
}  // namespace rigtwin::sim
