#pragma once
// Settled S1 beds of 1 000, 10 000 and 100 000 spheres, for the N-scaling rows of
// sim_scaling_bench.cpp. Settling 100 000 spheres by simulation costs ~10 min CPU here, so only
// the 10 000 bed is settled (s1_bed.hpp, 0.12 s of S1: at rest, the top of the loose fill lands
// at ~0.06 s); the others are made from it:
//  - N < 10 000: the N spheres nearest the axis, in a cylinder just wide enough for them
//    (R = rho_max + r + 0.05 r): the bed core, without the side-wall layer, relaxed 10 000 steps
//    (without it the contacts per particle climb from 0.6 to 1.8 over the first 10 000 steps);
//  - N > 10 000: copies of the settled bed stacked in the same 3 mm cylinder, each a layer
//    (its top + 1.05 r) above the one below, so nothing overlaps, then 8 000 steps (16 ms) for the
//    interfaces to close, and zeroed. A 10x taller bed, not a 10x wider one: side-by-side tiles of
//    a cylinder leave seams that must be thinned (tried: phi fell from 0.59 to 0.54 and the bed
//    kept 0.3 contacts per particle), while stacked copies keep every settled contact and the
//    same share of wall spheres.
// Measured (docs/performance.md, "Engine rates by N", 2026-12-14): phi 0.592 / 0.591 / 0.582 and
// 2.03 / 2.30 / 0.83 contacts per particle for 1 000 / 10 000 / 100 000. The stacked bed is not
// yet at rest after 16 ms (its interfaces still closing); ~25 000 steps would be needed.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <vector>

#include "s1_bed.hpp"

namespace rigtwin::bench {

/// A bed and the cylinder it sits in.
struct ScaledBed {
  ParticleStore particles;
  double container_radius_m = cRc_m;
};

inline constexpr std::int64_t cSettleSteps = 60000;      ///< 0.12 s of S1
inline constexpr std::int64_t cStackRelaxSteps = 8000;   ///< 16 ms: the top copy drops ~1.4 mm
inline constexpr std::int64_t cCoreRelaxSteps = 10000;   ///< 20 ms: the cut edge settles on its wall

namespace detail {

// The bed after inSteps of S1 in its own container, at rest (velocities zeroed).
inline ScaledBed relaxed(ScaledBed inBed, std::int64_t inSteps) {
  Simulation sim(s1_config(1, inBed.container_radius_m), std::move(inBed.particles));
  sim.step(inSteps);
  sim.zero_velocities();
  inBed.particles = sim.particles();
  return inBed;
}

inline ScaledBed core_of(const ParticleStore& inBed, std::size_t inN) {
  const auto x = inBed.positions();
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  auto rho = [&](std::size_t i) { return std::hypot(x[i].x, x[i].y); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rho(a) < rho(b); });
  ScaledBed out;
  for (std::size_t k = 0; k < inN; ++k) out.particles.add(s1_sphere(x[order[k]]));
  out.container_radius_m = rho(order[inN - 1]) + 1.05 * cR_m;
  return relaxed(std::move(out), cCoreRelaxSteps);
}

inline ScaledBed stacked(const ParticleStore& inBed, std::size_t inN) {
  double top_m = 0.0;
  for (const Vec3& p : inBed.positions()) top_m = std::max(top_m, p.z);
  const double layer_m = top_m + cR_m + 0.05 * cR_m;  // a copy's floor spheres clear the top below
  ScaledBed out;
  for (std::size_t k = 0; out.particles.size() < inN; ++k)
    for (const Vec3& p : inBed.positions()) {
      if (out.particles.size() == inN) break;
      out.particles.add(s1_sphere({p.x, p.y, p.z + static_cast<double>(k) * layer_m}));
    }
  return relaxed(std::move(out), cStackRelaxSteps);
}

}  // namespace detail

/// The bed of N spheres (1 000, 10 000 or 100 000; any N works), made once per N.
inline const ScaledBed& scaled_bed(std::size_t inN) {
  static std::map<std::size_t, ScaledBed> cache;
  auto it = cache.find(inN);
  if (it != cache.end()) return it->second;
  const ParticleStore& base = settled_bed(10000, cSettleSteps);
  ScaledBed bed;
  if (inN == 10000) {
    bed.particles = base;
  } else if (inN < 10000) {
    bed = detail::core_of(base, inN);
  } else {
    bed = detail::stacked(base, inN);
  }
  return cache.emplace(inN, std::move(bed)).first->second;
}

}  // namespace rigtwin::bench
