#pragma once
// Tangential force, Eq. 13 as read in reference-physics.md and as LIGGGHTS `tangential history`
// (peers/README): a Mindlin spring k_t = 8 G* sqrt(R* xi) on the tangential displacement xi_t
// accumulated over the contact's life, projected into the current tangent plane each step,
// plus damping gamma_t v_t; Coulomb limit |F_t| <= mu |F_n| with F_n including its damping.
// The limit applies to the TOTAL tangential force, spring plus damping (as LAMMPS GRANULAR
// `tangential mindlin` checks it): when the trial force exceeds mu |F_n| it is scaled onto the
// limit and the spring is reset to carry that force alone. LIGGGHTS checks only the
// spring and adds damping below the limit, so at the onset of a fast sliding contact its total
// can exceed mu |F_n| (9 % too much tangential impulse in Chung & Ooi's oblique impact test 4);
// the peers' packings agree within 0.002 with either convention (peers/README). Measured here:
// LIGGGHTS' check in rigtwin raises the S1 phi by 0.0010 over eight seeds (docs/performance.md,
// "phi over insertion seeds"), the same size as the rolling-form difference (rolling_cdt.hpp).
#include <cmath>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct MindlinTangential {
  static constexpr const char* cName = "mindlin_history";
  struct Params {
    double kt_coef = 0.0;     ///< 8 G*
    double damp_sqrt = 0.0;   ///< gamma_t = damp_sqrt sqrt(k_t m*) + damp_lin k_t
    double damp_lin_s = 0.0;
    double mu = 0.0;
    double root_kt_coef = 0.0;  ///< sqrt(8 G*): sqrt(k_t m*) = sqrt(8 G*) sqrt(a m*)
  };
  struct State {
    Vec3 spring_m{};  ///< xi_t
    [[nodiscard]] bool live() const noexcept { return spring_m.x != 0.0 || spring_m.y != 0.0 || spring_m.z != 0.0; }
    void reset() noexcept { spring_m = {}; }
    void flip() noexcept { spring_m = -spring_m; }  ///< the same contact seen from j
    /// Checkpoints (contact_record.hpp): the spring as seen from the record's id_i.
    void save(ContactRecord& ioR) const noexcept { ioR.tangential_m = spring_m; }
    void load(const ContactRecord& inR) noexcept { spring_m = inR.tangential_m; }
  };
  static Params make_params(const PairMaterial& inM) noexcept {
    return {8.0 * inM.g_star_pa, inM.tangential_damping_sqrt, inM.tangential_damping_linear_s, inM.friction,
            std::sqrt(8.0 * inM.g_star_pa)};
  }
  /// @param inLoad Coulomb load |F_n| (N), adhesion offset included.
  [[nodiscard]] RIGTWIN_FORCE_INLINE static Vec3 evaluate(const Params& inP, const PairGeometry& inG, const NormalForce& inFn,
                                     double inLoad, State& ioS) noexcept {
    const double kt = inP.kt_coef * inFn.contact_radius_m;
    // Project the stored spring into the current tangent plane, then add this step's slip.
    Vec3 s = ioS.spring_m;
    s -= dot(s, inG.n) * inG.n;
    s += inG.dt_s * inG.vt_m_s;
    // sqrt(k_t m*) = sqrt(8 G*) sqrt(a m*): one square root fewer (every normal law gives sqrt(a m*)).
    const double root_kt_m = inP.root_kt_coef * inFn.root_a_meff;
    const double gamma = inP.damp_sqrt * root_kt_m + inP.damp_lin_s * kt;
    Vec3 ft = -kt * s - gamma * inG.vt_m_s;
    const double ft2 = norm2(ft);
    const double fmax = inP.mu * inLoad;
    // Sliding: scale the force onto the Coulomb limit. The spring alone carries the Coulomb force
    // while sliding (Luding 2008, Granular Matter 10:235): storing spring = limit + damping
    // instead (LAMMPS) leaves a spring pointing the wrong way after fast sliding, which drives the
    // contact once the slip slows. Selects, not branches (geometry.hpp): x * 1.0 == x, so a
    // sticking contact keeps its force bit for bit.
    const bool slide = ft2 > fmax * fmax;
    const bool stiff = kt > 0.0;
    const double scale = slide ? (stiff ? fmax / std::sqrt(ft2) : 0.0) : 1.0;
    ft *= scale;
    const double to_spring = stiff ? -1.0 / kt : 0.0;
    const Vec3 s_slide = to_spring * ft;
    s.x = slide ? s_slide.x : s.x;
    s.y = slide ? s_slide.y : s.y;
    s.z = slide ? s_slide.z : s.z;
    ioS.spring_m = s;
    return ft;
  }
};

}  // namespace rigtwin::sim::contact
