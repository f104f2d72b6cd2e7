#pragma once
// Linear spring-dashpot normal force, k_n in N/m (the paper's Table 1 "stiffness" axis):
//   F_n = k_n xi + c xi_dot, c = 2 |beta| sqrt(k_n m*), beta = ln e / sqrt(ln^2 e + pi^2),
// which gives t_c = pi / sqrt(k_n/m* - (c/2m*)^2) and e = exp(-c t_c / 2m*) exactly
// (reference-physics.md). Not clamped (the classical model; the restitution formula assumes it).
// contact_radius is still sqrt(R* xi) so that a Mindlin tangential law can sit on top of it.
#include <cmath>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct LinearSpringDashpot {
  static constexpr const char* cName = "linear_spring_dashpot";
  struct Params {
    double kn_n_m = 0.0;
    double damp_coef = 0.0;  ///< 2 |beta| sqrt(k_n): c = damp_coef sqrt(m*)
  };
  using State = NoState;
  static Params make_params(const PairMaterial& inM) noexcept {
    return {inM.linear_stiffness_n_m,
            2.0 * std::abs(restitution_beta(inM.restitution)) * std::sqrt(inM.linear_stiffness_n_m)};
  }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static NormalForce evaluate(const Params& inP, const PairGeometry& inG) noexcept {
    const double elastic = inP.kn_n_m * inG.overlap_m;
    const double c = inP.damp_coef * std::sqrt(inG.m_eff_kg);
    const double a = std::sqrt(inG.r_eff_m * inG.overlap_m);
    // sqrt(a m*) for the Mindlin damping; removed by the optimiser when no law reads it.
    return {elastic, elastic + c * inG.overlap_rate_m_s, a, inP.kn_n_m, std::sqrt(a * inG.m_eff_kg)};
  }
};

}  // namespace rigtwin::sim::contact
