// Yang et al. 2020, Table 1, checked rather than assumed (issue 14, "The paper, checked"): what
// overlap do the paper's linear stiffnesses k_n = 5e8 ... 9e10 N/m give under the bed's own
// weight, and can that overlap produce the porosity differences the table reports (0.13 ... 0.485,
// rising with k_n)? Prints one JSON document (docs/paper_table1.json, cited from docs/twin.md).
//
// The estimate, per particle size d and measuring position (A, B, C at 5, 14, 23 mm above the
// floor of the paper's 30 mm container, Sec. 4, filled to the top):
//  - vertical stress at depth h = H - z: sigma = phi rho_p g h (hydrostatic: no Janssen wall
//    support, so an upper bound), times (1 + Gamma) for the peak of a vibration of intensity Gamma;
//  - mean normal contact force from the stress (Christoffersen, Mehrabadi & Nemat-Nasser, J. Appl.
//    Mech. 48, 339, 1981, for equal spheres: sigma = phi Z <F> / (pi d^2)): <F> = pi d^2 sigma / (phi Z);
//  - linear-spring overlap delta = <F> / k_n (the paper's Eq. 9 spring without damping);
//  - the packing's volumetric strain from an affine compression by delta at every contact,
//    eps_V ~ 3 delta / d, hence a change of packing density d(phi) ~ phi eps_V and of porosity -d(phi);
//  - the real steel contact for comparison: Hertz overlap delta_H = (9 F^2 / (16 E*^2 R*))^(1/3),
//    E* = E / (2 (1 - nu^2)), R* = d / 4, E = 200 GPa, nu = 0.3 (reference-physics.md, Hertz);
//  - the linear contact's duration t_c = pi sqrt(m* / k_n), m* = m / 2 (undamped half period), and
//    the time step a DEM run with it needs, dt <= t_c / 20 (the usual stability margin).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <nlohmann/json.hpp>

int main() {
  constexpr double rho_p = 7980.0;   // kg/m^3, Sec. 4
  constexpr double g = 9.81;
  constexpr double H = 30e-3;        // m, the simulated container's height (Sec. 4), filled
  constexpr double phi = 0.60;       // packing density of the bed (Table 1: porosity ~0.35-0.45)
  constexpr double Z = 6.0;          // coordination number of a random packing at rest
  constexpr double E = 200e9, nu = 0.3;
  const double e_star = E / (2.0 * (1.0 - nu * nu));
  const double positions_m[] = {5e-3, 14e-3, 23e-3};
  const char* names[] = {"A", "B", "C"};
  const double k_n[] = {5e8, 1e9, 5e9, 1e10, 5e10, 8e10, 9e10};  // N/m, Table 1's columns x 1e10
  const double gammas[] = {0.0, 5.0};

  nlohmann::json out;
  out["source"] = "Yang et al., Materials 2020, Table 1 (k_n 0.05e10 ... 9e10 N/m; positions A, B, C)";
  out["assumptions"] = {{"container_height_m", H}, {"packing_density", phi}, {"coordination_number", Z},
                        {"particle_density_kg_m3", rho_p}, {"youngs_modulus_pa", E}, {"poisson_ratio", nu}};
  nlohmann::json rows = nlohmann::json::array();
  double max_dphi = 0.0;
  for (const double d : {300e-6, 30e-6}) {
    const double m = rho_p * std::numbers::pi / 6.0 * d * d * d;
    for (std::size_t p = 0; p < 3; ++p) {
      const double depth = H - positions_m[p];
      for (const double gamma : gammas) {
        const double sigma = phi * rho_p * g * depth * (1.0 + gamma);
        const double force = std::numbers::pi * d * d * sigma / (phi * Z);
        const double delta_h = std::cbrt(9.0 * force * force / (16.0 * e_star * e_star * (d / 4.0)));
        for (const double k : k_n) {
          const double delta = force / k;
          const double dphi = phi * 3.0 * delta / d;
          max_dphi = std::max(max_dphi, dphi);
          const double t_c = std::numbers::pi * std::sqrt(0.5 * m / k);
          rows.push_back({{"diameter_m", d},
                          {"position", names[p]},
                          {"depth_m", depth},
                          {"gamma", gamma},
                          {"k_n_n_per_m", k},
                          {"mean_contact_force_n", force},
                          {"overlap_m", delta},
                          {"overlap_over_diameter", delta / d},
                          {"porosity_change", -dphi},
                          {"hertz_steel_overlap_over_diameter", delta_h / d},
                          {"contact_time_s", t_c},
                          {"dt_needed_s", t_c / 20.0}});
        }
      }
    }
  }
  out["rows"] = rows;
  out["largest_porosity_change"] = max_dphi;
  out["table1_porosity_span"] = {{"300um_mono_A", {0.175, 0.368}}, {"30um_gauss_C", {0.358, 0.485}}};
  out["conclusion"] =
      "Under the bed's own weight, even at Gamma = 5, the softest k_n of Table 1 (5e8 N/m) overlaps "
      "contacts by at most ~4e-9 of a diameter, changing the porosity by < 1e-8: no k_n in 5e8-9e10 N/m "
      "can produce the table's 0.13-0.49 range or its rise with k_n through overlap. Those k_n are stiffer "
      "than a Hertzian steel contact at these forces (overlap ~6e-6 to 2e-5 of a diameter), and their "
      "contact times are 3e-8 to 2.5e-9 s for 300 um and 1e-9 to 8e-11 s for 30 um particles, needing "
      "dt of 1e-9 to 4e-12 s: the table's trend points to the integration (a time step too long for the "
      "stiffness) or to unsettled beds, not to elastic overlap.";
  std::puts(out.dump(2).c_str());
  return 0;
}
