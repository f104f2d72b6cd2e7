#pragma once
// Van der Waals attraction, Eq. 14 (Hamaker): F = A_H R* / (6 s^2) along the line of centres,
// s the surface gap, s = D_min = 0.165 nm once in contact, F = 0 beyond the 1 um cut-off.
// The paper writes sqrt(R1 R2/(R1+R2)); the dimensionally right form has R* (reference-physics.md).
// A_H = 24 pi D_min^2 gamma with gamma = w/2 (so the contact value A_H R*/(6 D_min^2) = 2 pi w R*,
// the DMT pull-off). Coulomb load: the attraction presses the surfaces together, so it is added
// to |F_n| (friction_offset = 2 F, since the force itself enters F_n with a minus sign).
#include <algorithm>
#include <numbers>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct VdwAdhesion {
  static constexpr const char* cName = "vdw";
  struct Params {
    double hamaker_j = 0.0;
    double d_min_m = 0.165e-9;
    double cutoff_m = 1.0e-6;
  };
  using State = NoState;
  static Params make_params(const PairMaterial& inM) noexcept {
    const double gamma = 0.5 * inM.work_of_adhesion_j_m2;
    return {24.0 * std::numbers::pi * inM.vdw_min_separation_m * inM.vdw_min_separation_m * gamma,
            inM.vdw_min_separation_m, inM.vdw_cutoff_m};
  }
  RIGTWIN_FORCE_INLINE static double range_m(const Params& inP, double) noexcept { return inP.hamaker_j > 0.0 ? inP.cutoff_m : 0.0; }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static AdhesionForce evaluate(const Params& inP, const PairGeometry& inG, State&) noexcept {
    const double gap = -inG.overlap_m;
    if (gap > inP.cutoff_m || inP.hamaker_j == 0.0) return {};
    const double s = std::max(gap, inP.d_min_m);
    const double f = inP.hamaker_j * inG.r_eff_m / (6.0 * s * s);
    return {-f, 2.0 * f, true};
  }
};

/// Both, as the paper: JKR while the JKR contact lives (touching, then down to xi_c), van der
/// Waals across the gap otherwise. Adding van der Waals inside a JKR contact would count the
/// same surface energy twice.
struct JkrVdwAdhesion {
  static constexpr const char* cName = "jkr_vdw";
  struct Params {
    JkrAdhesion::Params jkr;
    VdwAdhesion::Params vdw;
  };
  using State = JkrAdhesion::State;
  static Params make_params(const PairMaterial& inM) noexcept {
    return {JkrAdhesion::make_params(inM), VdwAdhesion::make_params(inM)};
  }
  RIGTWIN_FORCE_INLINE static double range_m(const Params& inP, double inReff) noexcept {
    return std::max(JkrAdhesion::range_m(inP.jkr, inReff), VdwAdhesion::range_m(inP.vdw, inReff));
  }
  [[nodiscard]] RIGTWIN_FORCE_INLINE static AdhesionForce evaluate(const Params& inP, const PairGeometry& inG, State& ioS) noexcept {
    const AdhesionForce j = JkrAdhesion::evaluate(inP.jkr, inG, ioS);
    if (j.active) return j;
    NoState none;
    return VdwAdhesion::evaluate(inP.vdw, inG, none);
  }
};

}  // namespace rigtwin::sim::contact
