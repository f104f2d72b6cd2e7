// Long engine runs (label "long"): equal spheres settled into a random packing (Scott & Kilgour
// 1969 random close packing 0.64; random loose 0.55-0.60; peers/README S1 0.59), and a bed
// shaken at Gamma = 10 in three axes without losing a particle.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine_test_util.hpp"

namespace rigtwin::sim {
namespace {

using test::cR;

// Solid fraction in a coaxial cylinder of radius inRho between z0 and z1: spheres wholly inside
// radially count with their exact slab volume (spherical caps); spheres cut by the side are
// counted by their slab volume times the fraction of their centre-plane area inside, which is
// accurate to O((r/rho)^2) and enough for a 0.58-0.64 window.
double solid_fraction(const ParticleStore& inP, double inRho, double inZ0, double inZ1) {
  auto slab = [](double r, double a, double b) {  // volume of a sphere of radius r between a and b (centre 0)
    a = std::clamp(a, -r, r);
    b = std::clamp(b, -r, r);
    auto prim = [r](double z) { return std::numbers::pi * (r * r * z - z * z * z / 3.0); };
    return prim(b) - prim(a);
  };
  double v = 0.0;
  for (std::size_t i = 0; i < inP.size(); ++i) {
    const Vec3 x = inP.positions()[i];
    const double r = inP.radii()[i];
    const double rho = std::hypot(x.x, x.y);
    if (rho > inRho + r) continue;
    const double part = slab(r, inZ0 - x.z, inZ1 - x.z);
    if (rho <= inRho - r) {
      v += part;
    } else {
      v += part * std::clamp((inRho - rho + r) / (2.0 * r), 0.0, 1.0);
    }
  }
  return v / (std::numbers::pi * inRho * inRho * (inZ1 - inZ0));
}

EngineConfig peer_s1(double inRc) {
  EngineConfig cfg = test::bare_config(test::peer_material(), 2e-6);
  cfg.model.tangential = TangentialModel::mindlin_history;
  cfg.model.rolling = RollingModel::cdt;
  cfg.gravity_m_s2 = {0, 0, -9.81};
  cfg.skin_m = 60e-6;
  add_cylinder_container(cfg, inRc, 0.0, std::nullopt);
  return cfg;
}

TEST(EngineLong, SettledEqualSpheresPackBetweenRandomLooseAndClose) {
  const double rc = 2.4e-3;
  Simulation sim(peer_s1(rc), test::random_bed(3000, rc, 20e-3, 12345));
  sim.step(50000);  // 0.1 s
  EXPECT_LT(sim.kinetic_energy().total_j(), 1e-9);
  double ztop = 0.0;
  for (const auto& x : sim.particles().positions()) ztop = std::max(ztop, x.z);
  const double phi = solid_fraction(sim.particles(), 0.7 * rc, 6.0 * cR, ztop - 6.0 * cR);
  EXPECT_GT(phi, 0.58);
  EXPECT_LT(phi, 0.64);
  EXPECT_EQ(sim.particles_lost(), 0u);
}

TEST(EngineLong, ThreeAxisShakingAtGammaTenLosesNoParticle) {
  const double rc = 2e-3;
  EngineConfig cfg = peer_s1(rc);
  cfg.walls.clear();
  add_cylinder_container(cfg, rc, 0.0, 12e-3);  // with a lid
  const double f = 50.0;
  const double amp = 10.0 * 9.81 / std::pow(2.0 * std::numbers::pi * f, 2);  // Gamma = A w^2 / g = 10
  for (int a = 0; a < 3; ++a) cfg.motion.axes[static_cast<std::size_t>(a)] = SineMotion{amp, f, 0.7 * a, 0.0, 0.02};
  Simulation sim(cfg, test::random_bed(600, rc, 8e-3, 99));
  sim.step(50000);  // 0.1 s = 5 cycles
  EXPECT_EQ(sim.particles_lost(), 0u);
  EXPECT_LT(sim.max_overlap_ratio(), 0.2);
}

}  // namespace
}  // namespace rigtwin::sim
