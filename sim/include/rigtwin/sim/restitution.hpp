#pragma once
// Restitution of the viscoelastic Hertz law (Eq. 11) and the inverse problem A_n(e), by an
// accurate integration of one collision (reference-physics.md: "integrate m* xi'' = -F_n(xi, xi')
// for one collision and solve for A_n by bisection").
//
// In units xi0 = (m* v^2 / E)^{2/5}, t0 = xi0 / v (E = (4/3) Y* sqrt(R*)) the collision reads
//   x'' = -max(0, x^{3/2} + (3/2) a sqrt(x) x'),  x(0) = 0, x'(0) = 1,  a = A_n / t0,
// so e depends on a alone (Ramirez et al., PRE 60, 4465, 1999: e falls with v^{1/5}).
namespace rigtwin::sim {

/// e for dimensionless damping a = A_n / t0 (RK4, 4000 steps per unit time, end-point located by
/// linear interpolation). e(0) = 1.
[[nodiscard]] double brilliantov_restitution_dimensionless(double inA);

/// e of a collision at impact speed v for the given pair (SI).
[[nodiscard]] double brilliantov_restitution(double inAn_s, double inMeff_kg, double inReff_m,
                                             double inYstar_pa, double inSpeed_m_s);

/// A_n (s) such that the collision at inSpeed_m_s has restitution inE (0 < e <= 1), by bisection.
[[nodiscard]] double brilliantov_an_from_restitution(double inE, double inMeff_kg, double inReff_m,
                                                     double inYstar_pa, double inSpeed_m_s);

}  // namespace rigtwin::sim
