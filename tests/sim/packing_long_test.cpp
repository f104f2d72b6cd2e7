// Random close packing of frictionless spheres against Desmond & Weeks (Phys. Rev. E 90, 022204,
// 2014): phi_RCP = 0.634 + 0.0658 delta + 0.0857 S delta^2 (delta = sigma / <R> <= 0.4, S the
// skewness, 0 for a Gaussian; reference-physics.md). Frictionless spheres deposited under
// gravity and allowed to come to rest pack close to RCP, so the settled bed, measured exactly in
// the peer region away from the floor, side wall and surface (sim/measure.hpp), should land
// near the formula for an equal-size and a Gaussian bed, and the Gaussian bed denser by about
// 0.0658 delta.
//
// Softened (Y = 1e7 Pa) glass-density spheres with the automatic time step (0.2 t_R of the
// smallest sphere). Tolerance 0.02 on each: the protocol differs (gravity deposition into a container of 20 mean
// diameters vs. their periodic compression), which costs a little density near the walls and
// the floor even inside the measurement region; the difference between the two beds cancels
// most of that, so it is held to within 0.012 of the formula (label "long": ~2 min).
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"

namespace rigtwin::sim {
namespace {

std::string frictionless_scene(const std::string& inPsd) {
  return R"(
[scene]
name = "frictionless RCP"
[[materials]]
name = "glass-soft"
youngs_modulus_pa = 1e7
poisson_ratio = 0.3
density_kg_m3 = 2500
restitution = 0.3
friction = 0.0
rolling_friction = 0.0
[contact]
normal = "hertz_mindlin_restitution"
tangential = "none"
rolling = "none"
adhesion = "none"
[time_step]
rayleigh_fraction = 0.2
[container]
diameter_m = 6e-3
height_m = 30e-3
[particles]
count = 5000
)" + inPsd + R"(
[insertion]
method = "random"
seed = 2014
solid_fraction = 0.25
[[stages]]
kind = "settle"
max_time_s = 0.2
min_time_s = 0.05
kinetic_energy_below_j = 1e-12
check_interval_s = 5e-3
[measure]
peer_region = true
)";
}

double settled_phi(const std::string& inPsd) {
  const SceneSpec scene = parse_scene(frictionless_scene(inPsd), "packing_long_test.toml", ".");
  const RunReport r = run_scene(scene, RunOptions{{}, 2});
  EXPECT_EQ(r.particles_lost, 0u);
  EXPECT_TRUE(r.measurements.peer.has_value());
  return r.measurements.peer ? r.measurements.peer->packing_fraction : 0.0;
}

TEST(PackingLong, FrictionlessSpheresSettleNearDesmondWeeksRcp) {
  // sigma / mean of the diameter (= sigma / <R>) of a Gaussian with sigma = 0.25 mean cut at
  // +-2 sigma: the cut narrows it to 0.8796 sigma (truncated normal, 1 - 2 z phi(z) / (2 Phi(z) - 1)).
  const double delta = 0.25 * 0.8796;
  const double mono = settled_phi("[particles.psd]\nkind = \"mono\"\ndiameter_m = 300e-6\n");
  const double gauss = settled_phi("[particles.psd]\nkind = \"gaussian\"\nmean_m = 300e-6\nstd_m = 75e-6\ncut_sigmas = 2\n");
  const double dw_mono = 0.634;
  const double dw_gauss = 0.634 + 0.0658 * delta;  // S = 0 for a Gaussian
  std::cout << "frictionless settled beds: mono phi = " << mono << " (D&W " << dw_mono << "), Gaussian phi = " << gauss
            << " (D&W " << dw_gauss << ")\n";
  EXPECT_NEAR(mono, dw_mono, 0.02) << "equal spheres";
  EXPECT_NEAR(gauss, dw_gauss, 0.02) << "Gaussian, delta = " << delta;
  EXPECT_NEAR(gauss - mono, dw_gauss - dw_mono, 0.012) << "polydispersity raises RCP (Desmond & Weeks)";
}

}  // namespace
}  // namespace rigtwin::sim
