#pragma once
// Elastic-plastic spring-dashpot rolling resistance (Ai et al., Powder Technol. 206, 269, 2011,
// model type C; LIGGGHTS `epsd`). A rolling spring torque M_k accumulates -k_r dtheta with
// dtheta = w_rel,t dt, is projected into the tangent plane each step and limited to
// M_max = mu_r R* F_n (elastic part); below the limit a viscous torque -C_r w_rel,t is added,
// C_r = 2 eta_r sqrt(I_r k_r). k_r = 2.25 k_n mu_r^2 R*^2 (Ai et al. Eq. 13, k_n the secant
// normal stiffness); I_r = 1 / (1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2)) (Ai et al. Eq. 15).
#include <algorithm>
#include <cmath>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct RollingEpsd {
  static constexpr const char* cName = "epsd";
  /// Its spring torque beside Mindlin's spring is 6 doubles of history per contact, a layout GCC
  /// 12 does not vectorize; through the batched loop one lane at a time it ran at 0.54x the S1
  /// baseline (bench/sim_scaling_bench, idle), so it keeps the scalar pair loop.
  static constexpr bool cScalarOnly = true;
  struct Params {
    double mu_r = 0.0;
    double eta_r = 0.0;
  };
  struct State {
    Vec3 torque_n_m{};  ///< M_k
    [[nodiscard]] bool live() const noexcept { return torque_n_m.x != 0.0 || torque_n_m.y != 0.0 || torque_n_m.z != 0.0; }
    void reset() noexcept { torque_n_m = {}; }
    void flip() noexcept { torque_n_m = -torque_n_m; }  ///< the same contact seen from j
    /// Checkpoints (contact_record.hpp): the spring torque as seen from the record's id_i.
    void save(ContactRecord& ioR) const noexcept { ioR.rolling_n_m = torque_n_m; }
    void load(const ContactRecord& inR) noexcept { torque_n_m = inR.rolling_n_m; }
  };
  static Params make_params(const PairMaterial& inM) noexcept { return {inM.rolling_friction, inM.rolling_damping}; }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static Vec3 evaluate(const Params& inP, const PairGeometry& inG, const NormalForce& inFn,
                                     State& ioS) noexcept {
    Vec3 w = inG.w_rel_rad_s;
    w -= dot(w, inG.n) * inG.n;
    const double kr = 2.25 * inFn.secant_stiffness_n_m * inP.mu_r * inP.mu_r * inG.r_eff_m * inG.r_eff_m;
    Vec3 mk = ioS.torque_n_m;
    mk -= dot(mk, inG.n) * inG.n;
    mk -= (kr * inG.dt_s) * w;
    const double mmax = inP.mu_r * inG.r_eff_m * std::max(inFn.elastic_n, 0.0);
    const double m2 = norm2(mk);
    // Selects, not branches (geometry.hpp): both sides are computed, one is kept.
    const bool slip = m2 > mmax * mmax;
    const double scale = m2 > 0.0 ? mmax / std::sqrt(m2) : 0.0;
    const double ii = 1.0 / inG.inv_inertia_i + inG.mass_i * inG.radius_i * inG.radius_i;
    const bool j_rotates = inG.inv_inertia_j > 0.0;  // false for a wall
    const double ij = j_rotates ? 1.0 / inG.inv_inertia_j + inG.mass_j * inG.radius_j * inG.radius_j : 0.0;
    const double ir = j_rotates ? 1.0 / (1.0 / ii + 1.0 / ij) : ii;
    const double cr = 2.0 * inP.eta_r * std::sqrt(ir * kr);
    const Vec3 limited = scale * mk;
    const Vec3 viscous = mk - cr * w;
    const Vec3 out{slip ? limited.x : viscous.x, slip ? limited.y : viscous.y, slip ? limited.z : viscous.z};
    mk = Vec3{slip ? limited.x : mk.x, slip ? limited.y : mk.y, slip ? limited.z : mk.z};
    ioS.torque_n_m = mk;
    return out;
  }
};

}  // namespace rigtwin::sim::contact
