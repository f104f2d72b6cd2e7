#pragma once
// Packing density from an experiment (seed paper Eq. 8):
//   rho = (m_p / rho_p) / ((pi D^2 / 4) H),  H = mean of the bed heights read round the rim,
// with a standard uncertainty after the GUM (JCGM 100:2008): type A for the heights' spread
// (s / sqrt(n)), type B for the balance resolution (rectangular, res / sqrt(12)), the diameter
// tolerance (rectangular, tol / sqrt(3)) and the particle density (as given), combined in
// quadrature of relative sensitivities (rho ~ m rho_p^-1 D^-2 H^-1).
#include <cstddef>
#include <vector>

namespace rigtwin::model {

struct DensityInput {
  double powder_mass_kg = 0.0;             ///< m_p
  double particle_density_kg_m3 = 0.0;     ///< rho_p (material density)
  double container_diameter_m = 0.0;       ///< D (inner)
  std::vector<double> heights_m;           ///< bed heights round the circumference
  std::size_t required_heights = 10;       ///< the rig's protocol (paper: 10 points)
  double balance_resolution_kg = 1e-5;     ///< 0.01 g balance by default
  double diameter_tolerance_m = 0.05e-3;   ///< +- half-width of D's tolerance
  double particle_density_uncertainty_kg_m3 = 0.0;  ///< standard uncertainty of rho_p
};

struct DensityResult {
  double packing_density = 0.0;        ///< solid fraction, dimensionless
  double standard_uncertainty = 0.0;   ///< combined standard uncertainty of packing_density
  double bulk_density_kg_m3 = 0.0;     ///< m_p / V_c
  double mean_height_m = 0.0;          ///< H
  double height_std_m = 0.0;           ///< sample std of the heights (n - 1)
  double container_volume_m3 = 0.0;    ///< (pi D^2 / 4) H
  // Relative standard uncertainty contributions (each u_i / rho), for the report.
  double rel_u_height = 0.0, rel_u_mass = 0.0, rel_u_diameter = 0.0, rel_u_particle_density = 0.0;
};

/// Throws rigtwin::InputError naming the field ("powder_mass", "heights[3]", ...) for a
/// non-finite or non-positive value or fewer heights than `required_heights`.
[[nodiscard]] DensityResult packing_density(const DensityInput& input);

}  // namespace rigtwin::model
