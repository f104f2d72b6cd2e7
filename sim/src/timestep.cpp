// Characteristic DEM times (timestep.hpp).
#include <cmath>
#include <numbers>

#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {

double rayleigh_time(double inRadius_m, double inDensity_kg_m3, double inYoung_pa, double inPoisson) {
  const double g = inYoung_pa / (2.0 * (1.0 + inPoisson));
  return std::numbers::pi * inRadius_m * std::sqrt(inDensity_kg_m3 / g) / (0.1631 * inPoisson + 0.8766);
}

double youngs_modulus_for_rayleigh_time(double inTime_s, double inRadius_m, double inDensity_kg_m3, double inPoisson) {
  // t_R = pi R sqrt(rho / G) / k  =>  G = rho (pi R / (k t_R))^2, Y = 2 (1 + nu) G.
  const double k = 0.1631 * inPoisson + 0.8766;
  const double g = inDensity_kg_m3 * std::pow(std::numbers::pi * inRadius_m / (k * inTime_s), 2);
  return 2.0 * (1.0 + inPoisson) * g;
}

double hertz_contact_time(double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s) {
  return 2.87 * std::pow(inMeff_kg * inMeff_kg / (inReff_m * inYstar_pa * inYstar_pa * inSpeed_m_s), 0.2);
}

double hertz_max_overlap(double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s) {
  return std::pow(15.0 * inMeff_kg * inSpeed_m_s * inSpeed_m_s / (16.0 * inYstar_pa * std::sqrt(inReff_m)), 0.4);
}

double linear_contact_time(double inMeff_kg, double inStiffness_n_m, double inRestitution) {
  const double c = 2.0 * std::abs(contact::restitution_beta(inRestitution)) * std::sqrt(inStiffness_n_m * inMeff_kg);
  const double half = c / (2.0 * inMeff_kg);
  return std::numbers::pi / std::sqrt(inStiffness_n_m / inMeff_kg - half * half);
}

double effective_youngs_modulus(double inY1, double inNu1, double inY2, double inNu2) {
  return 1.0 / ((1.0 - inNu1 * inNu1) / inY1 + (1.0 - inNu2 * inNu2) / inY2);
}

double effective_shear_modulus(double inY1, double inNu1, double inY2, double inNu2) {
  return 1.0 / (2.0 * (2.0 - inNu1) * (1.0 + inNu1) / inY1 + 2.0 * (2.0 - inNu2) * (1.0 + inNu2) / inY2);
}

}  // namespace rigtwin::sim
