// Packing density from an experiment (seed paper Eq. 8) with its GUM uncertainty budget.
#include "rigtwin/model/density.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "input_checks.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::model {

using detail::indexed;
using detail::require_non_negative;
using detail::require_positive;

DensityResult packing_density(const DensityInput& input) {
  require_positive(input.powder_mass_kg, "powder_mass");
  require_positive(input.particle_density_kg_m3, "particle_density");
  require_positive(input.container_diameter_m, "container_diameter");
  require_non_negative(input.balance_resolution_kg, "balance_resolution");
  require_non_negative(input.diameter_tolerance_m, "diameter_tolerance");
  require_non_negative(input.particle_density_uncertainty_kg_m3, "particle_density_uncertainty");
  for (std::size_t i = 0; i < input.heights_m.size(); ++i) {
    require_positive(input.heights_m[i], indexed("heights", i));
  }
  // The protocol's count, and never fewer than two: a spread (type A) needs two readings.
  const std::size_t n = input.heights_m.size();
  const std::size_t needed = std::max<std::size_t>(input.required_heights, 2);
  if (n < needed) {
    throw InputError("heights", "expected at least " + std::to_string(needed) + " readings, got " +
                                    std::to_string(n));
  }

  DensityResult r;
  double sum = 0.0;
  for (double h : input.heights_m) sum += h;
  const double nd = static_cast<double>(n);
  r.mean_height_m = sum / nd;
  double ss = 0.0;
  for (double h : input.heights_m) ss += (h - r.mean_height_m) * (h - r.mean_height_m);
  r.height_std_m = std::sqrt(ss / (nd - 1.0));

  // Eq. 8: rho = V_p / V_c = (m_p / rho_p) / ((pi D^2 / 4) H).
  const double d = input.container_diameter_m;
  r.container_volume_m3 = kPi * d * d / 4.0 * r.mean_height_m;
  r.bulk_density_kg_m3 = input.powder_mass_kg / r.container_volume_m3;
  r.packing_density = r.bulk_density_kg_m3 / input.particle_density_kg_m3;

  // GUM (JCGM 100:2008) for the product rho ~ m^1 rho_p^-1 D^-2 H^-1: relative standard
  // uncertainties add in quadrature, each weighted by its exponent.
  //  H:     type A, u(H) = s / sqrt(n) (the mean of n readings);
  //  m:     type B, resolution r read as a rectangular distribution of full width r: r / sqrt(12);
  //  D:     type B, tolerance +-t rectangular: t / sqrt(3), sensitivity 2;
  //  rho_p: as given (a standard uncertainty).
  r.rel_u_height = (r.height_std_m / std::sqrt(nd)) / r.mean_height_m;
  r.rel_u_mass = (input.balance_resolution_kg / std::sqrt(12.0)) / input.powder_mass_kg;
  r.rel_u_diameter = 2.0 * (input.diameter_tolerance_m / std::sqrt(3.0)) / d;
  r.rel_u_particle_density = input.particle_density_uncertainty_kg_m3 / input.particle_density_kg_m3;
  const double rel = std::sqrt(r.rel_u_height * r.rel_u_height + r.rel_u_mass * r.rel_u_mass +
                               r.rel_u_diameter * r.rel_u_diameter +
                               r.rel_u_particle_density * r.rel_u_particle_density);
  r.standard_uncertainty = r.packing_density * rel;
  return r;
}

}  // namespace rigtwin::model
