#pragma once
// JKR adhesion (Johnson, Kendall & Roberts 1971), with w the work of adhesion (w = 2 gamma for two
// like surfaces of surface energy gamma; LAMMPS' 3 pi gamma R* pull-off is the same force):
//   xi = a^2/R* - sqrt(2 pi w a / Y*),   F_JKR = 4 Y* a^3 / (3 R*) - sqrt(8 pi w Y* a^3).
// Pull-off F_c = (3/2) pi w R*. Hysteresis: the contact forms when the spheres touch (xi > 0) and
// survives into negative overlap down to xi_c = -(3/4) (pi^2 w^2 R* / Y*^2)^{1/3}.
// It composes with a Hertz normal law by adding F_JKR(xi) - F_Hertz(xi): with a Hertz normal law
// the elastic part is then exactly JKR, and the normal law's damping is kept. The Coulomb load is
// |F_n + 2 F_c| (Thornton; LAMMPS granular jkr), via friction_offset.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

/// Cube root to about 4 % (x > 0 and normal): the exponent divided by three in the bit pattern
/// (Kahan's cbrt seed; the constant centres the error). A starting value only: glibc's cbrt took a
/// fifth of a JKR bed's run time (perf, docs/performance.md "JKR contact radius").
[[nodiscard]] inline double cbrt_seed(double inX) noexcept {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(inX) / 3u + 0x2A9F7893782DA1CEull);
}

/// sqrt(a) of the JKR contact radius a (m) for overlap xi on the stable branch (a >= a at xi_c).
/// Newton on g(u) = u^4/R - c u - xi with u = sqrt(a) (xi = a^2/R - c sqrt(a), c = sqrt(2 pi w / Y)):
/// a polynomial, so no square root per step, convex and increasing beyond the turning point u_c
/// (g'(u_c) = 0). From any start beyond u_c the first step lands right of the root (convexity) and
/// the rest converge to it monotonically, so any such start is safe.
/// Cold start (inUStart = 0): the two limits joined, a = a_w at xi = 0 (a_w^3 = c^2 R^2) and
/// a = a_H + a_w^{3/2} / (2 sqrt(a_H)) for xi >> a_w^2 / R (a_H = sqrt(R xi), Hertz), 5 % high to
/// cover the seed's error: four steps on average where the Newton in a from a_H + 2 a_w took six,
/// each with a root and two divisions. Warm start: the contact's u of the last step (JkrAdhesion
/// State), which the overlap has moved by a step's worth: two steps, and no root for the start.
/// Either way the result agrees to 1e-15 (tests/sim/adhesion_law_test.cpp). The last step is taken
/// once |step| <= 1e-8 u: its error is then the square of that.
[[nodiscard]] inline double jkr_contact_sqrt_radius(double inXi, double inR, double inY, double inW,
                                                    double inUStart = 0.0) noexcept {
  const double c = std::sqrt(2.0 * std::numbers::pi * inW / inY);
  const double inv_r = 1.0 / inR;
  double u = inUStart;
  if (!(4.0 * u * u * u * inv_r - c > 0.0)) {  // no start, or one at or left of the turning point
    const double aw = cbrt_seed(c * c * inR * inR);
    const double ah = std::sqrt(inR * std::max(inXi, 0.0));
    u = std::sqrt(1.05 * (ah + aw / (1.0 + 2.0 * std::sqrt(ah / aw))));
  }
  for (int k = 0; k < 60; ++k) {
    const double u2 = u * u;
    const double g = u2 * u2 * inv_r - c * u - inXi;
    const double dg = 4.0 * u2 * u * inv_r - c;
    if (!(dg > 0.0)) break;  // reached the turning point a_c
    const double step = g / dg;
    u -= step;
    if (std::abs(step) <= 1e-8 * u) break;
  }
  return u;
}

/// JKR contact radius a (m) for overlap xi (jkr_contact_sqrt_radius squared, from a cold start).
[[nodiscard]] inline double jkr_contact_radius(double inXi, double inR, double inY, double inW) noexcept {
  const double u = jkr_contact_sqrt_radius(inXi, inR, inY, inW);
  return u * u;
}

/// F_JKR (positive repulsive) at contact radius a.
[[nodiscard]] inline double jkr_force(double inA, double inR, double inY, double inW) noexcept {
  const double a3 = inA * inA * inA;
  return 4.0 * inY * a3 / (3.0 * inR) - std::sqrt(8.0 * std::numbers::pi * inW * inY * a3);
}

/// xi_c < 0, the overlap at which a JKR contact breaks.
[[nodiscard]] inline double jkr_break_overlap(double inR, double inY, double inW) noexcept {
  return -0.75 * std::cbrt(std::numbers::pi * std::numbers::pi * inW * inW * inR / (inY * inY));
}

struct JkrAdhesion {
  static constexpr const char* cName = "jkr";
  struct Params {
    double y_star_pa = 0.0;
    double w_j_m2 = 0.0;
  };
  struct State {
    /// sqrt(a) of the last step while bonded (the Newton's warm start), else 0, so an unbonded
    /// State is the default one and dropping it at a rebuild changes nothing.
    double u_m05 = 0.0;
    std::uint8_t bonded = 0;
    [[nodiscard]] bool live() const noexcept { return bonded != 0; }
    void reset() noexcept {
      bonded = 0;
      u_m05 = 0.0;
    }
    /// Checkpoints (contact_record.hpp): the hysteresis flag, so a bond in negative overlap
    /// survives, and the warm start, so a restart continues bit for bit.
    void save(ContactRecord& ioR) const noexcept {
      ioR.adhesive = bonded;
      ioR.jkr_sqrt_radius_m05 = u_m05;
    }
    void load(const ContactRecord& inR) noexcept {
      bonded = inR.adhesive;
      u_m05 = inR.jkr_sqrt_radius_m05;
    }
  };
  static Params make_params(const PairMaterial& inM) noexcept { return {inM.y_star_pa, inM.work_of_adhesion_j_m2}; }
  RIGTWIN_FORCE_INLINE static double range_m(const Params& inP, double inReff) noexcept {
    return inP.w_j_m2 > 0.0 ? -jkr_break_overlap(inReff, inP.y_star_pa, inP.w_j_m2) : 0.0;
  }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static AdhesionForce evaluate(const Params& inP, const PairGeometry& inG, State& ioS) noexcept {
    const double xi = inG.overlap_m;
    if (xi > 0.0) {
      ioS.bonded = 1;
    } else if (ioS.bonded == 0 || xi <= jkr_break_overlap(inG.r_eff_m, inP.y_star_pa, inP.w_j_m2)) {
      ioS.reset();
      return {};
    }
    const double r = inG.r_eff_m;
    ioS.u_m05 = jkr_contact_sqrt_radius(xi, r, inP.y_star_pa, inP.w_j_m2, ioS.u_m05);
    const double a = ioS.u_m05 * ioS.u_m05;
    const double hertz = xi > 0.0 ? 4.0 / 3.0 * inP.y_star_pa * std::sqrt(r * xi) * xi : 0.0;
    const double fc = 1.5 * std::numbers::pi * inP.w_j_m2 * r;
    return {jkr_force(a, r, inP.y_star_pa, inP.w_j_m2) - hertz, 2.0 * fc, true};
  }
};

}  // namespace rigtwin::sim::contact
