#pragma once
// Settled S1 beds of 1 000, 10 000 and 100 000 spheres, for the N-scaling rows of
// sim_scaling_bench.cpp. Settling 100 000 spheres by simulation costs ~10 min CPU here, so only
// the 10 000 bed is settled (s1_bed.hpp, 0.12 s of S1: at rest, the top of the loose fill lands
// at ~0.06 s); the others are made from it:
//  - N < 10 000: the N spheres nearest the axis, in a cylinder just wide enough for them
//    (R = rho_max + r + 0.05 r): the bed core, without the side-wall layer, relaxed 10 000 steps
//    (without it the contacts per particle climb from 0.6 to 1.8 over the first 10 000 steps);
//  - N > 10 000: copies of the settled bed stacked in the same 3 mm cylinder, each a layer
//    (its top + 1.05 r) above the one below, so nothing overlaps, then 30 000 steps (60 ms) for
//    the interfaces to close and the column to come to rest, and zeroed. A 10x taller bed, not a
//    10x wider one: side-by-side tiles of a cylinder leave seams that must be thinned (tried: phi
//    fell from 0.59 to 0.54 and the bed kept 0.3 contacts per particle), while stacked copies keep
//    every settled contact and the same share of wall spheres.
// With 8 000 steps (16 ms) the 100 000 bed still had 0.83 contacts per particle against 2.30 for
// the 10 000 one: its interfaces were still closing. The relaxation runs on every core (3e9
// particle-steps for the 100 000 bed, ~5.5 min on one thread here; the engine is bitwise
// independent of the thread count, so the bed does not depend on the machine), and each
// bed records the largest sphere speed before it was zeroed, so a bench row shows how near to rest
// its bed was (docs/performance.md, "Engine rates by N").
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <span>
#include <thread>
#include <vector>

#include "s1_bed.hpp"

namespace rigtwin::bench {

/// A bed and the cylinder it sits in.
struct ScaledBed {
  ParticleStore particles;
  double container_radius_m = cRc_m;
  double end_max_speed_m_s = 0.0;  ///< the fastest sphere when the relaxation stopped
};

inline constexpr std::int64_t cSettleSteps = 60000;      ///< 0.12 s of S1
inline constexpr std::int64_t cStackRelaxSteps = 30000;  ///< 60 ms: the top copy drops ~1.4 mm, then rests
inline constexpr std::int64_t cCoreRelaxSteps = 10000;   ///< 20 ms: the cut edge settles on its wall

namespace detail {

inline double max_speed_m_s(std::span<const Vec3> inV) {
  double v2 = 0.0;
  for (const Vec3& v : inV) v2 = std::max(v2, v.x * v.x + v.y * v.y + v.z * v.z);
  return std::sqrt(v2);
}

// The bed after inSteps of S1 in its own container, at rest (velocities zeroed).
inline ScaledBed relaxed(ScaledBed inBed, std::int64_t inSteps) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Simulation sim(s1_config(threads, inBed.container_radius_m), std::move(inBed.particles));
  sim.step(inSteps);
  inBed.end_max_speed_m_s = max_speed_m_s(sim.particles().velocities());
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
    bed.end_max_speed_m_s = detail::max_speed_m_s(base.velocities());
  } else if (inN < 10000) {
    bed = detail::core_of(base, inN);
  } else {
    bed = detail::stacked(base, inN);
  }
  return cache.emplace(inN, std::move(bed)).first->second;
}

}  // namespace rigtwin::bench
