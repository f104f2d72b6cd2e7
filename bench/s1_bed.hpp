#pragma once
// The peer S1 law and bed (shared/peer-scene.md), shared by the engine benchmarks: 300 um spheres
// of soft 316L (Y = 5e7 Pa), Hertz-Mindlin restitution damping e = 0.5, Mindlin history mu = 0.3,
// CDT rolling mu_r = 0.015, dt = 2e-6 s, skin 60 um, vertical cylinder with a floor.
// The loose bed is random sequential addition at solid fraction 0.30, as peers/gen_init.py does.
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::bench {

using namespace rigtwin::sim;

inline constexpr double cR_m = 150e-6;       ///< particle radius
inline constexpr double cRc_m = 3e-3;        ///< S1 container radius
inline constexpr double cRho_kg_m3 = 7980.0; ///< 316L

inline MaterialProps s1_material() {
  MaterialProps m;
  m.name = "316L-soft";
  m.youngs_modulus_pa = 5e7;
  m.poisson_ratio = 0.3;
  m.density_kg_m3 = cRho_kg_m3;
  m.restitution = 0.5;
  m.friction = 0.3;
  m.rolling_friction = 0.015;
  return m;
}

/// The S1 engine configuration in a cylinder of radius inRc_m (S1: 3 mm).
inline EngineConfig s1_config(int inThreads, double inRc_m = cRc_m) {
  EngineConfig c;
  c.materials = {s1_material()};
  c.wall_materials = {s1_material()};
  c.model.normal = NormalModel::hertz_mindlin_restitution;
  c.model.tangential = TangentialModel::mindlin_history;
  c.model.rolling = RollingModel::cdt;
  c.dt.fixed_s = 2e-6;
  c.skin_m = 60e-6;
  c.threads = inThreads;
  add_cylinder_container(c, inRc_m, 0.0, std::nullopt);
  return c;
}

inline ParticleInit s1_sphere(const Vec3& inX) {
  ParticleInit p;
  p.radius_m = cR_m;
  p.density_kg_m3 = cRho_kg_m3;
  p.position_m = inX;
  return p;
}

/// Random non-overlapping spheres at solid fraction 0.30 in the S1 cylinder (binned for speed).
inline ParticleStore initial_bed(std::size_t inN) {
  const double vp = 4.0 / 3.0 * std::numbers::pi * cR_m * cR_m * cR_m;
  const double h = static_cast<double>(inN) * vp / (0.30 * std::numbers::pi * cRc_m * cRc_m);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cell = 2.0 * cR_m;
  std::map<std::tuple<int, int, int>, std::vector<Vec3>> bins;
  auto key = [&](const Vec3& x) {
    return std::tuple<int, int, int>{static_cast<int>(std::floor(x.x / cell)), static_cast<int>(std::floor(x.y / cell)),
                                     static_cast<int>(std::floor(x.z / cell))};
  };
  ParticleStore s;
  s.reserve(inN);
  const double rmax = cRc_m - cR_m - 0.1 * cR_m;
  while (s.size() < inN) {
    const double rr = rmax * std::sqrt(u(rng)), th = 2.0 * std::numbers::pi * u(rng);
    const Vec3 x{rr * std::cos(th), rr * std::sin(th), 1.1 * cR_m + (h - 2.2 * cR_m) * u(rng)};
    const auto [kx, ky, kz] = key(x);
    bool ok = true;
    for (int dx = -1; dx <= 1 && ok; ++dx)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dz = -1; dz <= 1 && ok; ++dz) {
          auto it = bins.find({kx + dx, ky + dy, kz + dz});
          if (it == bins.end()) continue;
          for (const auto& q : it->second) {
            if (norm2(q - x) < 4.0 * cR_m * cR_m) {
              ok = false;
              break;
            }
          }
        }
    if (!ok) continue;
    bins[{kx, ky, kz}].push_back(x);
    s.add(s1_sphere(x));
  }
  return s;
}

/// The S1 bed after inSteps of S1 from initial_bed, made once per (N, steps). The default 20 000
/// steps (0.04 s) is sim_engine_bench's "settled bed"; the top of a 10 000 bed (16.7 mm loose)
/// lands only after ~0.06 s, so a bed truly at rest needs ~60 000 steps (sim_scaling_bench).
inline const ParticleStore& settled_bed(std::size_t inN, std::int64_t inSteps = 20000) {
  static std::map<std::pair<std::size_t, std::int64_t>, ParticleStore> cache;
  auto it = cache.find({inN, inSteps});
  if (it == cache.end()) {
    // One thread: the result is bitwise that of any thread count (EngineDeterminism), and on a
    // shared machine two OpenMP threads spend their waits spinning.
    Simulation sim(s1_config(1), initial_bed(inN));
    sim.step(inSteps);
    it = cache.emplace(std::pair{inN, inSteps}, sim.particles()).first;
  }
  return it->second;
}

}  // namespace rigtwin::bench
