#pragma once
// Settled S1 beds of 1 000, 10 000 and 100 000 spheres with the same bed height, for the
// N-scaling rows of sim_scaling_bench.cpp. Settling 100 000 spheres by simulation costs ~10 min
// CPU here, so only the 10 000 bed is settled (s1_bed.hpp, 0.12 s of S1: at rest, the top of the
// loose fill lands at ~0.06 s); the others are cut from it:
//  - N < 10 000: the N spheres nearest the axis, in a cylinder just wide enough for them
//    (R = rho_max + r + 0.05 r): the bed core, without the side-wall layer;
//  - N > 10 000: square tiles (side 3.6 mm, corners 8 d from the S1 wall, so free of its
//    ordering) of the settled bed laid side by side in a cylinder of R = 3 mm sqrt(N / 10 000)
//    + 1 mm; a sphere that would overlap one already placed at a seam is
//    dropped, then the lowest N are kept and the bed relaxes for 2 000 steps (4 ms) and is
//    zeroed.
// Measured (docs/performance.md, "Engine rates by N"): phi in the peer region 0.59-0.60 and 2.0-2.3
// contacts per particle for all three (the 10 000 bed: 2.07), so the rows compare like with like.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "s1_bed.hpp"

namespace rigtwin::bench {

/// A bed and the cylinder it sits in.
struct ScaledBed {
  ParticleStore particles;
  double container_radius_m = cRc_m;
};

inline constexpr std::int64_t cSettleSteps = 60000;  ///< 0.12 s of S1

namespace detail {

// Grid of accepted centres for the seam overlap test (cell = d). Spheres of the same tile keep
// their settled contacts, so only other tiles' spheres are tested.
class CentreGrid {
 public:
  bool clear(const Vec3& inX, int inTile, double inMinDist_m) const {
    const auto k = key(inX);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = mCells.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == mCells.end()) continue;
          for (const auto& [q, tile] : it->second) {
            if (tile != inTile && norm2(q - inX) < inMinDist_m * inMinDist_m) return false;
          }
        }
    return true;
  }
  void add(const Vec3& inX, int inTile) { mCells[key(inX)].push_back({inX, inTile}); }

 private:
  static std::array<int, 3> key(const Vec3& inX) {
    const double c = 2.0 * cR_m;
    return {static_cast<int>(std::floor(inX.x / c)), static_cast<int>(std::floor(inX.y / c)),
            static_cast<int>(std::floor(inX.z / c))};
  }
  std::map<std::array<int, 3>, std::vector<std::pair<Vec3, int>>> mCells;
};

inline ScaledBed core_of(const ParticleStore& inBed, std::size_t inN) {
  const auto x = inBed.positions();
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  auto rho = [&](std::size_t i) { return std::hypot(x[i].x, x[i].y); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rho(a) < rho(b); });
  ScaledBed out;
  for (std::size_t k = 0; k < inN; ++k) out.particles.add(s1_sphere(x[order[k]]));
  out.container_radius_m = rho(order[inN - 1]) + 1.05 * cR_m;
  return out;
}

inline ScaledBed tiled(const ParticleStore& inBed, std::size_t inN) {
  constexpr double cTile_m = 3.6e-3;
  ScaledBed out;
  out.container_radius_m = cRc_m * std::sqrt(static_cast<double>(inN) / 10000.0) + 1e-3;
  const double rin = out.container_radius_m - 1.05 * cR_m;
  const int tiles = static_cast<int>(std::ceil(out.container_radius_m / cTile_m)) + 1;
  std::vector<Vec3> kept;
  CentreGrid grid;
  for (int i = -tiles; i <= tiles; ++i)
    for (int j = -tiles; j <= tiles; ++j)
      for (const Vec3& p : inBed.positions()) {
        if (std::abs(p.x) >= 0.5 * cTile_m || std::abs(p.y) >= 0.5 * cTile_m) continue;
        const Vec3 q{p.x + i * cTile_m, p.y + j * cTile_m, p.z};
        const int tile = (i + tiles) * (2 * tiles + 1) + (j + tiles);
        if (std::hypot(q.x, q.y) > rin || !grid.clear(q, tile, 2.0 * cR_m)) continue;
        grid.add(q, tile);
        kept.push_back(q);
      }
  std::sort(kept.begin(), kept.end(), [](const Vec3& a, const Vec3& b) { return a.z < b.z; });
  kept.resize(std::min(kept.size(), inN));
  for (const Vec3& q : kept) out.particles.add(s1_sphere(q));
  Simulation sim(s1_config(2, out.container_radius_m), std::move(out.particles));
  sim.step(2000);
  sim.zero_velocities();
  out.particles = sim.particles();
  return out;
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
    bed = detail::tiled(base, inN);
  }
  return cache.emplace(inN, std::move(bed)).first->second;
}

}  // namespace rigtwin::bench
