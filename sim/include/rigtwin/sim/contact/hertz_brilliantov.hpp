#pragma once
// Viscoelastic Hertz, Eq. 11-12 (Brilliantov et al., PRE 53, 5382, 1996):
//   F_n = max(0, E xi^{3/2} + (3/2) A_n E sqrt(xi) xi_dot),  E = (4/3) Y* sqrt(R*).
// The paper writes min(0, -...): the same law with the opposite sign convention; the clamp stops
// the damping from pulling the spheres together. Eq. 12 writes E with sqrt(R1 R2 / (R1 + R2)),
// i.e. sqrt(R*), as here. A_n (a time) is solved from e at a reference speed
// (restitution.hpp); e then falls with impact speed (Ramirez et al., PRE 60, 4465, 1999).
#include <algorithm>
#include <cmath>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct HertzBrilliantov {
  static constexpr const char* cName = "hertz_brilliantov";
  struct Params {
    double elastic_coef = 0.0;  ///< (4/3) Y*
    double an_s = 0.0;          ///< A_n
  };
  using State = NoState;
  static Params make_params(const PairMaterial& inM) noexcept {
    return {4.0 / 3.0 * inM.y_star_pa, inM.brilliantov_an_s};
  }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static NormalForce evaluate(const Params& inP, const PairGeometry& inG) noexcept {
    const double a = std::sqrt(inG.r_eff_m * inG.overlap_m);  // sqrt(R* xi)
    const double kn = inP.elastic_coef * a;                    // E sqrt(xi)
    const double elastic = kn * inG.overlap_m;                 // E xi^{3/2}
    const double total = std::max(0.0, elastic + 1.5 * inP.an_s * kn * inG.overlap_rate_m_s);
    // sqrt(a m*) for the Mindlin damping; removed by the optimiser when no law reads it.
    return {elastic, total, a, kn, std::sqrt(a * inG.m_eff_kg)};
  }
};

}  // namespace rigtwin::sim::contact
