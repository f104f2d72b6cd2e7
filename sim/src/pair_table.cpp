// Mixed pair materials (pair_table.hpp).
#include "pair_table.hpp"

#include <cmath>

#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"
#include "rigtwin/sim/restitution.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim::detail {

contact::PairMaterial make_pair_material(const MaterialProps& inA, const MaterialProps& inB, const MixingRules& inMix,
                                         const ContactModelChoice& inModel, double inRefMeff_kg, double inRefReff_m) {
  contact::PairMaterial m;
  m.y_star_pa = effective_youngs_modulus(inA.youngs_modulus_pa, inA.poisson_ratio, inB.youngs_modulus_pa, inB.poisson_ratio);
  m.g_star_pa = effective_shear_modulus(inA.youngs_modulus_pa, inA.poisson_ratio, inB.youngs_modulus_pa, inB.poisson_ratio);
  m.restitution = mix(inMix.restitution, inA.restitution, inB.restitution);
  m.friction = mix(inMix.friction, inA.friction, inB.friction);
  m.rolling_friction = mix(inMix.rolling_friction, inA.rolling_friction, inB.rolling_friction);
  m.rolling_damping = mix(inMix.rolling_damping, inA.rolling_damping, inB.rolling_damping);
  // w = 2 gamma for like surfaces; unlike: w = 2 mix(gamma_a, gamma_b) (geometric: Berthelot).
  m.work_of_adhesion_j_m2 = 2.0 * mix(inMix.surface_energy, inA.surface_energy_j_m2, inB.surface_energy_j_m2);
  m.linear_stiffness_n_m = inModel.linear_stiffness_n_m;
  m.clamp_normal = inModel.clamp_normal_force;
  m.vdw_min_separation_m = inModel.vdw_min_separation_m;
  m.vdw_cutoff_m = inModel.vdw_cutoff_m;
  const double beta = std::abs(contact::restitution_beta(m.restitution));
  switch (inModel.normal) {
    case NormalModel::hertz_brilliantov:
      m.brilliantov_an_s = brilliantov_an_from_restitution(m.restitution, inRefMeff_kg, inRefReff_m, m.y_star_pa,
                                                           inModel.reference_speed_m_s);
      // Eq. 13: F_t,damp = A_t sqrt(R* xi) v_t with A_t = A_n Y/(1 - nu^2) = 2 Y* A_n; with
      // k_t = 8 G* sqrt(R* xi) that is gamma_t = (Y* A_n / (4 G*)) k_t.
      m.tangential_damping_linear_s = m.y_star_pa * m.brilliantov_an_s / (4.0 * m.g_star_pa);
      break;
    case NormalModel::hertz_mindlin_restitution:
      // gamma_t = 2 sqrt(5/6) |beta| sqrt(S_t m*), S_t = k_t (peers/README).
      m.tangential_damping_sqrt = 2.0 * std::sqrt(5.0 / 6.0) * beta;
      break;
    case NormalModel::linear_spring_dashpot:
      m.tangential_damping_sqrt = 2.0 * beta;  // the same damping ratio as the normal dashpot
      break;
  }
  return m;
}

}  // namespace rigtwin::sim::detail
