// Normal impacts: elastic Hertz (analytic contact time and overlap), Hertz-Mindlin restitution
// damping (peers/README measurements), sphere-wall impacts (Chung & Ooi 2011 tests 1-3) and the
// linear spring-dashpot (analytic t_c and e).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine_test_util.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {
namespace {

using test::bare_config;
using test::cR;
using test::peer_material;
using test::sphere;

struct ImpactResult {
  double contact_time_s = 0.0;
  double max_overlap_m = 0.0;
  double restitution = 0.0;
  double ke_ratio = 0.0;
};

// Two equal spheres approaching head-on along x at relative speed v.
ImpactResult pair_impact(const EngineConfig& inCfg, double inV) {
  ParticleStore s;
  const double gap = 0.2 * cR;
  s.add(sphere(1, {-cR - gap / 2, 0, 0}, {0.5 * inV, 0, 0}));
  s.add(sphere(2, {cR + gap / 2, 0, 0}, {-0.5 * inV, 0, 0}));
  Simulation sim(inCfg, std::move(s));
  const double ke0 = sim.kinetic_energy().total_j();
  ImpactResult r;
  int contact_steps = 0;
  bool touched = false;
  for (int k = 0; k < 2'000'000; ++k) {
    sim.step(1);
    const auto x = sim.particles().positions();
    const double overlap = 2.0 * cR - norm(x[1] - x[0]);
    r.max_overlap_m = std::max(r.max_overlap_m, overlap);
    if (overlap > 0.0) {
      ++contact_steps;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  r.contact_time_s = contact_steps * sim.dt_s();
  const auto v = sim.particles().velocities();
  r.restitution = (v[1].x - v[0].x) / inV;
  r.ke_ratio = sim.kinetic_energy().total_j() / ke0;
  return r;
}

// Reference: reference-physics.md, t_H = 2.87 (m*^2/(R* Y*^2 v))^{1/5},
// xi_max = (15 m* v^2 / (16 Y* sqrt R*))^{2/5}; elastic => kinetic energy recovered.
TEST(HertzCollision, ElasticHeadOnMatchesAnalyticContactTimeAndOverlap) {
  const double v = 0.5;
  const double mstar = 0.5 * test::sphere_mass(), rstar = 0.5 * cR;
  const double th = hertz_contact_time(mstar, rstar, test::y_star(), v);
  const double xmax = hertz_max_overlap(mstar, rstar, test::y_star(), v);
  EngineConfig cfg = bare_config(peer_material(1.0), th / 2000.0);
  const ImpactResult r = pair_impact(cfg, v);
  EXPECT_NEAR(r.contact_time_s / th, 1.0, 0.01);
  EXPECT_NEAR(r.max_overlap_m / xmax, 1.0, 0.01);
  EXPECT_NEAR(r.ke_ratio, 1.0, 1e-6);
  EXPECT_NEAR(r.restitution, 1.0, 1e-6);
}

// Reference: peers/README "Contact law": LIGGGHTS and LAMMPS measured e = 0.507 particle-particle
// and 0.502 against the wall at a 0.5 m/s impact with dt = 2e-6 s and e = 0.5.
TEST(HertzCollision, RestitutionDampingReproducesLiggghtsPairValue) {
  EngineConfig cfg = bare_config(peer_material(0.5), 2e-6);
  const ImpactResult r = pair_impact(cfg, 0.5);
  EXPECT_NEAR(r.restitution, 0.507, 0.003);
  // A fine step gives the law's own value, e = 0.5 to about 1 %.
  cfg.dt.fixed_s = 2e-8;
  EXPECT_NEAR(pair_impact(cfg, 0.5).restitution, 0.5, 0.005);
  // Speed independent (the point of this damping form).
  EXPECT_NEAR(pair_impact(cfg, 0.05).restitution, 0.5, 0.005);
}

ImpactResult wall_impact(EngineConfig inCfg, double inV) {
  add_cylinder_container(inCfg, 100 * cR, 0.0, std::nullopt);
  ParticleStore s;
  s.add(sphere(1, {0, 0, 1.1 * cR}, {0, 0, -inV}));
  Simulation sim(inCfg, std::move(s));
  const double ke0 = sim.kinetic_energy().total_j();
  ImpactResult r;
  int steps = 0;
  bool touched = false;
  for (int k = 0; k < 2'000'000; ++k) {
    sim.step(1);
    const double overlap = cR - sim.particles().positions()[0].z;
    r.max_overlap_m = std::max(r.max_overlap_m, overlap);
    if (overlap > 0.0) {
      ++steps;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  r.contact_time_s = steps * sim.dt_s();
  r.restitution = sim.particles().velocities()[0].z / inV;
  r.ke_ratio = sim.kinetic_energy().total_j() / ke0;
  return r;
}

// Chung & Ooi (2011) test 2: elastic sphere on a rigid plane: Hertz with R* = R, m* = m.
TEST(HertzCollision, ElasticSphereOnPlaneMatchesHertz) {
  const double v = 0.3;
  const double m = test::sphere_mass();
  const double th = hertz_contact_time(m, cR, test::y_star(), v);
  EngineConfig cfg = bare_config(peer_material(1.0), th / 2000.0);
  const ImpactResult r = wall_impact(cfg, v);
  EXPECT_NEAR(r.contact_time_s / th, 1.0, 0.01);
  EXPECT_NEAR(r.max_overlap_m / hertz_max_overlap(m, cR, test::y_star(), v), 1.0, 0.01);
  EXPECT_NEAR(r.ke_ratio, 1.0, 1e-6);
}

// Chung & Ooi (2011) test 3: restitution swept; peers/README: 0.502 against the wall at dt 2e-6.
TEST(HertzCollision, SphereOnPlaneRestitutionSweep) {
  EngineConfig cfg = bare_config(peer_material(0.5), 2e-6);
  EXPECT_NEAR(wall_impact(cfg, 0.5).restitution, 0.502, 0.003);
  for (double e : {0.1, 0.3, 0.7, 0.9}) {
    EngineConfig c = bare_config(peer_material(e), 2e-8);
    EXPECT_NEAR(wall_impact(c, 0.5).restitution, e, 0.01 * e + 0.002) << "e = " << e;
  }
}

// Reference: reference-physics.md, linear spring-dashpot t_c = pi / sqrt(k/m* - (c/2m*)^2),
// e = exp(-c t_c / 2m*).
TEST(LinearSpringDashpot, ContactTimeAndRestitutionMatchAnalytic) {
  const double k = 500.0;
  const double e = 0.6;
  EngineConfig cfg = bare_config(peer_material(e), 1e-8);
  cfg.model.normal = NormalModel::linear_spring_dashpot;
  cfg.model.linear_stiffness_n_m = k;
  const double tc = linear_contact_time(0.5 * test::sphere_mass(), k, e);
  cfg.dt.fixed_s = tc / 2000.0;
  const ImpactResult r = pair_impact(cfg, 0.4);
  EXPECT_NEAR(r.restitution, e, 0.005 * e);
  EXPECT_NEAR(r.contact_time_s / tc, 1.0, 0.01);
}

}  // namespace
}  // namespace rigtwin::sim
