#pragma once
// Small builders for the engine tests: the peer material (shared/peers/README: Y = 5e7 Pa,
// nu = 0.3, 316L density) and two-sphere / sphere-wall set-ups.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/particles.hpp"
#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::sim::test {

inline constexpr double cY = 5e7;
inline constexpr double cNu = 0.3;
inline constexpr double cRho = 7980.0;
inline constexpr double cR = 150e-6;

inline MaterialProps peer_material(double inE = 0.5, double inMu = 0.3, double inMuR = 0.015) {
  MaterialProps m;
  m.name = "316L-soft";
  m.youngs_modulus_pa = cY;
  m.poisson_ratio = cNu;
  m.density_kg_m3 = cRho;
  m.restitution = inE;
  m.friction = inMu;
  m.rolling_friction = inMuR;
  return m;
}

inline double sphere_mass(double inR = cR) { return 4.0 / 3.0 * std::numbers::pi * inR * inR * inR * cRho; }
inline double y_star() { return cY / (2.0 * (1.0 - cNu * cNu)); }

/// A configuration without walls or gravity and with a fixed time step.
inline EngineConfig bare_config(const MaterialProps& inM, double inDt) {
  EngineConfig c;
  c.materials = {inM};
  c.wall_materials = {inM};
  c.gravity_m_s2 = {};
  c.dt.fixed_s = inDt;
  c.model.tangential = TangentialModel::none;
  c.model.rolling = RollingModel::none;
  return c;
}

inline ParticleInit sphere(std::int64_t inId, Vec3 inPos, Vec3 inVel, double inR = cR) {
  ParticleInit p;
  p.id = inId;
  p.radius_m = inR;
  p.density_kg_m3 = cRho;
  p.position_m = inPos;
  p.velocity_m_s = inVel;
  return p;
}

/// N random non-overlapping spheres in a cylinder of radius inRc (random sequential addition,
/// like peers/gen_init.py), z in [r, inHeight].
inline ParticleStore random_bed(std::size_t inN, double inRc, double inHeight, std::uint32_t inSeed, double inR = cR) {
  ParticleStore s;
  s.reserve(inN);
  std::mt19937_64 rng(inSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> placed;
  const double rmax = inRc - inR - 0.05 * 2.0 * inR;
  std::size_t tries = 0;
  while (placed.size() < inN && tries < inN * 2000) {
    ++tries;
    const double rr = rmax * std::sqrt(u(rng)), th = 2.0 * std::numbers::pi * u(rng);
    const Vec3 x{rr * std::cos(th), rr * std::sin(th), inR * 1.1 + (inHeight - 2.2 * inR) * u(rng)};
    bool ok = true;
    for (const auto& q : placed) {
      if (norm2(q - x) < 4.0 * inR * inR) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    placed.push_back(x);
    s.add(sphere(static_cast<std::int64_t>(placed.size()), x, {}, inR));
  }
  return s;
}

}  // namespace rigtwin::sim::test
