#pragma once
// The contact geometry of a sphere pair and of a sphere against a wall (private), filled into
// contact/geometry.hpp's PairGeometry for every law. Law-independent, so it lives outside the
// kernel template: the per-contact functions are inline (they run in the pair loop, which must
// inline them); the wall lists and container_box run once per rebuild and are compiled once
// (contact_geometry.cpp).
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "cell_grid.hpp"
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/contact/geometry.hpp"

namespace rigtwin::sim::detail {

/// A wall where it is now.
struct WallRuntime {
  WallSpec::Kind kind = WallSpec::Kind::plane;
  Vec3 point{};
  Vec3 normal{0.0, 0.0, 1.0};
  double radius_m = 0.0;
  Vec3 velocity_m_s{};
  std::uint32_t material = 0;
};

/// One sphere of a pair, as the pair geometry needs it.
struct PairSide {
  double radius_m, inv_mass, inv_inertia, mass_kg;
  Vec3 omega_rad_s;
};

/// The geometry of the pair i, j (contact/geometry.hpp conventions) from inD = x_j - x_i and
/// inVij = v_i - v_j. One definition for the scalar and the batched loops, so their bits agree.
/// (Filled through a reference: returned by value, GCC 12 keeps the struct copy and the batched
/// loop no longer vectorizes.)
RIGTWIN_FORCE_INLINE void pair_geometry(contact::PairGeometry& g, const Vec3& inD, const Vec3& inVij, const PairSide& inI,
                                        const PairSide& inJ, double inDt) noexcept {
  const double r2 = norm2(inD);
  const double ri = inI.radius_m, rj = inJ.radius_m;
  const double rs = ri + rj;
  const double rinv = 1.0 / std::sqrt(r2);
  const Vec3 nrm = rinv * inD;
  g.overlap_m = rs - r2 * rinv;
  const Vec3 vr = inVij + cross(ri * inI.omega_rad_s + rj * inJ.omega_rad_s, nrm);
  const double vn = dot(vr, nrm);
  g.overlap_rate_m_s = vn;
  g.n = nrm;
  g.vt_m_s = vr - vn * nrm;
  g.w_rel_rad_s = inI.omega_rad_s - inJ.omega_rad_s;
  g.r_eff_m = ri * rj / rs;
  g.m_eff_kg = 1.0 / (inI.inv_mass + inJ.inv_mass);
  g.inv_inertia_i = inI.inv_inertia;
  g.inv_inertia_j = inJ.inv_inertia;
  g.mass_i = inI.mass_kg;
  g.mass_j = inJ.mass_kg;
  g.radius_i = ri;
  g.radius_j = rj;
  g.dt_s = inDt;
}

/// Distance from the particle centre to the wall surface (inside the container > 0) and the
/// unit normal from the particle towards the wall.
RIGTWIN_FORCE_INLINE double wall_distance(const WallRuntime& inW, const Vec3& inX, Vec3* outN = nullptr) noexcept {
  if (inW.kind == WallSpec::Kind::plane) {
    if (outN) *outN = -inW.normal;
    return dot(inX - inW.point, inW.normal);
  }
  const double dx = inX.x - inW.point.x, dy = inX.y - inW.point.y;
  const double rho = std::sqrt(dx * dx + dy * dy);
  if (outN) {
    const double inv = 1.0 / rho;
    *outN = rho > 0.0 ? Vec3{dx * inv, dy * inv, 0.0} : Vec3{1.0, 0.0, 0.0};
  }
  return inW.radius_m - rho;
}

/// The geometry of sphere i against a wall at distance inDist along the unit normal inN (from
/// wall_distance): R* = r and m* = m for a flat wall (peers/README), also for the cylinder; the
/// wall does not rotate, so its inverse inertia, mass and radius stay 0.
RIGTWIN_FORCE_INLINE void wall_geometry(contact::PairGeometry& g, double inDist, const Vec3& inN, const Vec3& inV,
                                        const Vec3& inOmega, const Vec3& inWallVelocity, double inRadius, double inMass,
                                        double inInvInertia, double inDt) noexcept {
  g.overlap_m = inRadius - inDist;
  const Vec3 vr = inV - inWallVelocity + cross(inRadius * inOmega, inN);
  const double vn = dot(vr, inN);
  g.overlap_rate_m_s = vn;
  g.n = inN;
  g.vt_m_s = vr - vn * inN;
  g.w_rel_rad_s = inOmega;
  g.r_eff_m = inRadius;
  g.m_eff_kg = inMass;
  g.inv_inertia_i = inInvInertia;
  g.mass_i = inMass;
  g.radius_i = inRadius;
  g.dt_s = inDt;
}

/// Wall w's list at a rebuild: the particles i with wall_distance < R_i + inExtra (within reach
/// until the next rebuild), ascending.
void particles_near_wall(const WallRuntime& inW, std::span<const Vec3> inPos, std::span<const double> inRadius, double inExtra,
                         std::vector<std::uint32_t>& outList);

/// The box the container's walls enclose, widened by inMargin, for the cell grid (the axis-
/// aligned floor and lid planes and the cylinder; other planes leave the box open).
[[nodiscard]] Box container_box(std::span<const WallRuntime> inWalls, double inMargin) noexcept;

}  // namespace rigtwin::sim::detail
