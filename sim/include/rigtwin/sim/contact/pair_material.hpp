#pragma once
// The mixed material values of one pair of materials (particle-particle or particle-wall), from
// which every law builds its own Params once at set-up. Filled by make_pair_material()
// (sim/src/pair_table.cpp) from two MaterialProps, the mixing rules and the model choice.
namespace rigtwin::sim::contact {

struct PairMaterial {
  double y_star_pa = 0.0;          ///< 1/Y* = (1-nu1^2)/Y1 + (1-nu2^2)/Y2
  double g_star_pa = 0.0;          ///< 1/G* = 2(2-nu1)(1+nu1)/Y1 + 2(2-nu2)(1+nu2)/Y2
  double restitution = 0.0;        ///< mixed e
  double friction = 0.0;           ///< mixed mu
  double rolling_friction = 0.0;   ///< mixed mu_r
  double rolling_damping = 0.0;    ///< mixed eta_r (EPSD)
  double work_of_adhesion_j_m2 = 0.0;  ///< w (= 2 gamma for like surfaces)
  double brilliantov_an_s = 0.0;   ///< A_n of Eq. 11 (s), solved from e at the reference speed
  double linear_stiffness_n_m = 0.0;
  bool clamp_normal = false;       ///< hertz_mindlin_restitution: limitForce
  /// Tangential damping gamma_t = sqrt_coef * sqrt(k_t m*) + linear_coef * k_t, set from the
  /// normal model so the tangential law stays independent of it (see pair_table.cpp).
  double tangential_damping_sqrt = 0.0;
  double tangential_damping_linear_s = 0.0;
  double vdw_min_separation_m = 0.165e-9;
  double vdw_cutoff_m = 1.0e-6;
};

}  // namespace rigtwin::sim::contact
