#pragma once
// Characteristic DEM times (reference-physics.md "Time step" and "Normal force").
namespace rigtwin::sim {

/// Rayleigh time t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = Y / (2 (1 + nu)).
[[nodiscard]] double rayleigh_time(double inRadius_m, double inDensity_kg_m3, double inYoung_pa, double inPoisson);
/// Its inverse in Y: the Young's modulus whose Rayleigh time is inTime_s (the twin softens the
/// modulus so that its fixed time step is a set fraction of t_R).
[[nodiscard]] double youngs_modulus_for_rayleigh_time(double inTime_s, double inRadius_m, double inDensity_kg_m3,
                                                      double inPoisson);
/// Elastic Hertz contact time t_H = 2.87 (m*^2 / (R* Y*^2 v))^{1/5}.
[[nodiscard]] double hertz_contact_time(double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s);
/// Elastic Hertz maximum overlap xi_max = (15 m* v^2 / (16 Y* sqrt R*))^{2/5}.
[[nodiscard]] double hertz_max_overlap(double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s);
/// Linear spring-dashpot contact time t_c = pi / sqrt(k/m* - (c/2m*)^2), c = 2|beta| sqrt(k m*).
[[nodiscard]] double linear_contact_time(double inMeff_kg, double inStiffness_n_m, double inRestitution);
/// Y* of two materials: 1/Y* = (1-nu1^2)/Y1 + (1-nu2^2)/Y2.
[[nodiscard]] double effective_youngs_modulus(double inY1, double inNu1, double inY2, double inNu2);
/// G* of two materials: 1/G* = 2(2-nu1)(1+nu1)/Y1 + 2(2-nu2)(1+nu2)/Y2.
[[nodiscard]] double effective_shear_modulus(double inY1, double inNu1, double inY2, double inNu2);

}  // namespace rigtwin::sim
