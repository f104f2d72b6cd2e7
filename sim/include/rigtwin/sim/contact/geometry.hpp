#pragma once
// What every contact law gets: the pair geometry and kinematics, computed once per contact by the
// generic loop. A law reads only what it needs; unused fields are removed by the optimiser once
// the law is inlined (HOOMD-style evaluators).
#include "rigtwin/sim/contact_record.hpp"
#include "rigtwin/sim/vec3.hpp"

/// Contact-law members are inlined into the force loop whatever the optimiser's size heuristics
/// say: a law left out of line makes the loop store the whole PairGeometry to memory and call it
/// (measured: 24 % of the S1 run in two out-of-line laws, perf on GCC 12 -O3).
#define RIGTWIN_FORCE_INLINE [[gnu::always_inline]] inline

namespace rigtwin::sim::contact {

/// Sign conventions: n points from i to j (for a wall: from the particle to the wall); overlap
/// xi = R_i + R_j - |r_j - r_i| > 0 in contact (Eq. 11); overlap_rate = d xi / dt > 0 while
/// approaching; vt is the tangential velocity of i's contact point relative to j's;
/// w_rel = omega_i - omega_j (omega_i for a wall). Normal forces are returned positive = repulsive.
struct PairGeometry {
  double overlap_m = 0.0;
  double overlap_rate_m_s = 0.0;
  Vec3 n{};
  Vec3 vt_m_s{};
  Vec3 w_rel_rad_s{};
  double r_eff_m = 0.0;        ///< R* = R_i R_j / (R_i + R_j); R_i for a wall
  double m_eff_kg = 0.0;       ///< m* = m_i m_j / (m_i + m_j); m_i for a wall
  double inv_inertia_i = 0.0;  ///< 1 / I_i (1 / (kg m^2))
  double inv_inertia_j = 0.0;  ///< 1 / I_j; 0 for a wall (it does not rotate)
  double mass_i = 0.0;
  double mass_j = 0.0;         ///< 0 for a wall
  double radius_i = 0.0;
  double radius_j = 0.0;       ///< 0 for a wall
  double dt_s = 0.0;
};

/// The normal law's answer. `elastic` is the conservative part (used by CDT rolling), `total`
/// includes damping (and the clamp, where the law clamps), `contact_radius` is a = sqrt(R* xi)
/// for Hertz laws (the tangential Mindlin stiffness needs it), `secant_stiffness` = elastic / xi.
/// `root_a_meff` = sqrt(a m*), which every normal law returns (the restitution Hertz law has it
/// from its damping anyway), so the Mindlin damping sqrt(k_t m*) = sqrt(8 G*) sqrt(a m*) needs no
/// choice between two formulas (a per-lane branch in the batched loop, pair_batch.hpp). Where no
/// law reads it the optimiser drops it.
///
/// Laws are written branch-free (selects, `c ? a : b` on values, never an early return) so that
/// the batched pair loop can evaluate 8 contacts per AVX-512 instruction; a select computes both
/// sides, so a side that may divide by zero or take sqrt of a negative is fine as long as the
/// select discards it.
struct NormalForce {
  double elastic_n = 0.0;
  double total_n = 0.0;
  double contact_radius_m = 0.0;
  double secant_stiffness_n_m = 0.0;
  double root_a_meff = 0.0;
};

/// The adhesion law's answer: extra normal force (positive repulsive, so attraction < 0), the
/// offset it adds to the Coulomb load, and whether the pair interacts at all.
struct AdhesionForce {
  double normal_n = 0.0;
  double friction_offset_n = 0.0;
  bool active = false;
};

/// Empty per-contact state for laws without history; [[no_unique_address]] makes it free.
/// It has nothing to save to a checkpoint (ContactRecord) and nothing to load from one.
struct NoState {
  [[nodiscard]] constexpr bool live() const noexcept { return false; }
  constexpr void reset() noexcept {}
  constexpr void save(ContactRecord&) const noexcept {}
  constexpr void load(const ContactRecord&) noexcept {}
};

}  // namespace rigtwin::sim::contact
