#pragma once
// Constant directional torque rolling resistance, Eq. 10, the model of LIGGGHTS
// `rolling_friction cdt` (peers/README): M_r = -mu_r (k_n xi) R* w_rel / |w_rel|, k_n xi the
// elastic Hertz force and w_rel with its component along n (the twist) removed. Eq. 10 writes
// R_i; LIGGGHTS (and the peer scene) use R*, as here. Anti-chatter: the magnitude is limited so
// that this torque alone cannot reverse w_rel within one step:
// |M_r| <= |w_rel| / (dt (1/I_i + 1/I_j)) (reference-physics.md).
// Two differences from LIGGGHTS' rolling_model_cdt.h, both deliberate: LIGGGHTS normalizes the
// whole w_rel and then drops the torque's normal part, so a twisting contact gets less rolling
// resistance (|w_t|/|w| of the full torque), and it has no limiter, so the torque chatters.
// Together they make rigtwin's S1 bed 0.0010 looser in phi over eight seeds; the tangential
// limit (mindlin_tangential.hpp) accounts for as much (docs/performance.md, "phi over
// insertion seeds").
#include <algorithm>
#include <cmath>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct RollingCdt {
  static constexpr const char* cName = "cdt";
  struct Params {
    double mu_r = 0.0;
  };
  using State = NoState;
  static Params make_params(const PairMaterial& inM) noexcept { return {inM.rolling_friction}; }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static Vec3 evaluate(const Params& inP, const PairGeometry& inG, const NormalForce& inFn,
                                     State&) noexcept {
    Vec3 w = inG.w_rel_rad_s;
    w -= dot(w, inG.n) * inG.n;
    const double w2 = norm2(w);
    // Selects, not branches (geometry.hpp): w = 0 gives factor 0 and no torque.
    const bool rolling = w2 > 0.0;
    const double inv_w = rolling ? 1.0 / std::sqrt(w2) : 0.0;
    // Change of |w_rel| per unit torque over one step.
    const double reverse = inG.dt_s * (inG.inv_inertia_i + inG.inv_inertia_j);
    const double torque = inP.mu_r * std::max(inFn.elastic_n, 0.0) * inG.r_eff_m;
    // factor = min(torque, |w| / reverse) / |w|.
    const double factor = torque * reverse * inv_w < 1.0 ? torque * inv_w : 1.0 / reverse;
    return (-factor) * w;
  }
};

}  // namespace rigtwin::sim::contact
