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
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

/// JKR contact radius a (m) for overlap xi on the stable branch (a >= a at xi_c); Newton on the
/// convex f(a) = a^2/R - sqrt(2 pi w a / Y) - xi from the right converges monotonically.
[[nodiscard]] inline double jkr_contact_radius(double inXi, double inR, double inY, double inW) noexcept {
  const double c = std::sqrt(2.0 * std::numbers::pi * inW / inY);
  const double aw = std::cbrt(2.0 * std::numbers::pi * inW * inR * inR / inY);  // a^2/R = c sqrt(a)
  double a = std::sqrt(inR * std::max(inXi, 0.0)) + 2.0 * aw;
  for (int k = 0; k < 60; ++k) {
    const double sa = std::sqrt(a);
    const double f = a * a / inR - c * sa - inXi;
    const double df = 2.0 * a / inR - 0.5 * c / sa;
    if (!(df > 0.0)) break;  // reached the turning point a_c
    const double step = f / df;
    a -= step;
    if (std::abs(step) <= 1e-15 * a) break;
  }
  return a;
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
    std::uint8_t bonded = 0;
    [[nodiscard]] bool live() const noexcept { return bonded != 0; }
    void reset() noexcept { bonded = 0; }
    /// Checkpoints (contact_record.hpp): the hysteresis flag, so a bond in negative overlap survives.
    void save(ContactRecord& ioR) const noexcept { ioR.adhesive = bonded; }
    void load(const ContactRecord& inR) noexcept { bonded = inR.adhesive; }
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
      ioS.bonded = 0;
      return {};
    }
    const double r = inG.r_eff_m;
    const double a = jkr_contact_radius(xi, r, inP.y_star_pa, inP.w_j_m2);
    const double hertz = xi > 0.0 ? 4.0 / 3.0 * inP.y_star_pa * std::sqrt(r * xi) * xi : 0.0;
    const double fc = 1.5 * std::numbers::pi * inP.w_j_m2 * r;
    return {jkr_force(a, r, inP.y_star_pa, inP.w_j_m2) - hertz, 2.0 * fc, true};
  }
};

}  // namespace rigtwin::sim::contact
