// Chung & Ooi (2011) test 4: oblique impact of a sphere on a plane at constant speed, varying
// angle. Rigid-body impulse theory fixes the gross-sliding regime exactly: with impulse ratio
// mu, Delta v_t = mu (1 + e) v_n and omega R = (5/2) mu (1 + e) v_n (solid sphere). At small
// angles the contact sticks: the tangential impulse stays below the Coulomb bound and the
// contact point's tangential speed is brought to (about) zero or reversed, Delta v_t >= (2/7) v_t
// (Maw, Barber & Fawcett 1976; Thornton et al. 2011).
#include <gtest/gtest.h>

#include <cmath>

#include "engine_test_util.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {
namespace {

using test::cR;

struct Rebound {
  double vn_out, vt_out, omega_y;
};

Rebound impact(double inVn, double inVt, double inMu) {
  MaterialProps m = test::peer_material(0.5, inMu, 0.0);
  EngineConfig cfg = test::bare_config(m, hertz_contact_time(test::sphere_mass(), cR, test::y_star(), inVn) / 3000.0);
  cfg.model.tangential = TangentialModel::mindlin_history;
  // Impulse theory assumes a repulsive normal force; the unclamped peer damping pulls slightly at
  // the end of a contact, and mu |F_n| then adds friction impulse (17 % here), so clamp.
  cfg.model.clamp_normal_force = true;
  add_cylinder_container(cfg, 1000 * cR, 0.0, std::nullopt);
  ParticleStore s;
  s.add(test::sphere(1, {0, 0, 1.001 * cR}, {inVt, 0, -inVn}));
  Simulation sim(cfg, std::move(s));
  bool touched = false;
  for (int k = 0; k < 1'000'000; ++k) {
    sim.step(1);
    const double overlap = cR - sim.particles().positions()[0].z;
    if (overlap > 0.0) touched = true;
    if (touched && overlap <= 0.0) break;
  }
  const auto v = sim.particles().velocities()[0];
  return {v.z, v.x, sim.particles().angular_velocities()[0].y};
}

TEST(ObliqueImpact, GrossSlidingMatchesImpulseTheory) {
  const double vn = 0.5, mu = 0.3;
  for (double tan_angle : {3.0, 5.0, 10.0}) {
    const double vt = tan_angle * vn;
    const Rebound r = impact(vn, vt, mu);
    const double e = r.vn_out / vn;
    const double dvt = vt - r.vt_out;
    EXPECT_NEAR(dvt, mu * (1.0 + e) * vn, 0.01 * mu * (1.0 + e) * vn) << "tan = " << tan_angle;
    // Sphere rolls forward: omega_y > 0 for motion along +x on a floor below (contact at -z).
    EXPECT_NEAR(r.omega_y * cR, 2.5 * mu * (1.0 + e) * vn, 0.01 * 2.5 * mu * (1.0 + e) * vn) << "tan = " << tan_angle;
  }
}

TEST(ObliqueImpact, SmallAnglesStick) {
  const double vn = 0.5, mu = 0.3;
  for (double tan_angle : {0.1, 0.3}) {
    const double vt = tan_angle * vn;
    const Rebound r = impact(vn, vt, mu);
    const double e = r.vn_out / vn;
    const double dvt = vt - r.vt_out;
    EXPECT_LT(dvt, 0.9 * mu * (1.0 + e) * vn) << "tan = " << tan_angle;  // clearly below the Coulomb bound
    // Angular impulse about the centre is R x the tangential impulse: omega R = (5/2) Delta v_t
    // for a solid sphere, whatever the friction law (no rolling resistance here).
    EXPECT_NEAR(r.omega_y * cR, 2.5 * dvt, 1e-3 * 2.5 * dvt) << "tan = " << tan_angle;
    // Sticking: the slip of the contact point, v_t - omega R, is mostly arrested by separation.
    // (Rolling without slip would be exactly Delta v_t = (2/7) v_t; a damped Mindlin spring
    // leaves a small residual slip or reversal, Maw et al. 1976, so only "mostly" is checked.)
    const double slip_out = r.vt_out - r.omega_y * cR;
    EXPECT_LT(std::abs(slip_out), 0.15 * vt) << "tan = " << tan_angle;
  }
}

}  // namespace
}  // namespace rigtwin::sim
