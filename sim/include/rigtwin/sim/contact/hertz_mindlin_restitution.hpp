#pragma once
// Hertz normal force with the restitution-based damping of LIGGGHTS `model hertz` / EDEM, whose
// restitution does not depend on impact speed (peers/README "Contact law"):
//   F_n = (4/3) Y* sqrt(R* xi) xi + gamma_n xi_dot,  gamma_n = 2 sqrt(5/6) |beta| sqrt(S_n m*),
//   S_n = 2 Y* sqrt(R* xi),  beta = ln e / sqrt(ln^2 e + pi^2).
// Not clamped by default (peers use limitForce off: a slight attraction at the end of a contact);
// PairMaterial::clamp_normal turns the clamp on.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

/// beta of the restitution damping; e in (0, 1]. beta(1) = 0.
[[nodiscard]] inline double restitution_beta(double inE) noexcept {
  const double l = std::log(inE);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

struct HertzMindlinRestitution {
  static constexpr const char* cName = "hertz_mindlin_restitution";
  struct Params {
    double elastic_coef = 0.0;  ///< (4/3) Y*
    double damp_coef = 0.0;     ///< 2 sqrt(5/6) |beta| sqrt(2 Y*)
    /// max(F_n, floor): 0 with the clamp, -inf without. A number, not a bool, so the batched
    /// loop (pair_batch.hpp) keeps every lane in doubles.
    double floor_n = -std::numeric_limits<double>::infinity();
  };
  using State = NoState;
  static Params make_params(const PairMaterial& inM) noexcept {
    const double beta = std::abs(restitution_beta(inM.restitution));
    return {4.0 / 3.0 * inM.y_star_pa, 2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * inM.y_star_pa),
            inM.clamp_normal ? 0.0 : -std::numeric_limits<double>::infinity()};
  }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static NormalForce evaluate(const Params& inP, const PairGeometry& inG) noexcept {
    const double a = std::sqrt(inG.r_eff_m * inG.overlap_m);
    const double kn = inP.elastic_coef * a;                              // secant k_n = F/xi
    const double elastic = kn * inG.overlap_m;
    // gamma_n = 2 sqrt(5/6)|beta| sqrt(2 Y* a m*)
    const double root_am = std::sqrt(a * inG.m_eff_kg);
    const double gamma = inP.damp_coef * root_am;
    const double total = std::max(elastic + gamma * inG.overlap_rate_m_s, inP.floor_n);
    return {elastic, total, a, kn, root_am};
  }
};

}  // namespace rigtwin::sim::contact
