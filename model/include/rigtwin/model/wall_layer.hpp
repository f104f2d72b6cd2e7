#pragma once
// Mapping a bed's Eq. 8 reading from the container it was simulated in onto another one (issue
// 14, "The container's size"). The twin's container is scaled down to ~20 particle radii, so the
// loose layers along its side wall, its floor and its free surface weigh several times more in
// its Eq. 8 reading than in the real container. The model is layers that keep their thickness in
// particle diameters when the container changes, so each weighs as its share of the bed:
//   phi_Eq8(R, H) = phi_core + S(R) + V / H + 2 K / (R H),
//   S(R) = sum_k Delta_k [(R - a_k)^2 - (R - b_k)^2] / R^2     side-wall layer (shells a_k..b_k
//          from the wall, Delta_k = phi_k - phi_core inside the layer, 0 beyond),
//   V    = M_col / (pi R_c^2) - phi_core H_0                      floor and surface layers, an excess
//          per unit floor area (a length), from the solid M_col of the column R_c = R_0 - layer,
//   K    = what is left of the bed's own reading, per unit length of the rim (an area): the
//          corners where the side-wall layer meets the floor and the surface.
// phi_core and Delta_k come from the radial profile at heights clear of the floor and surface
// layers (sim/radial_profile.hpp). K makes the model reproduce the bed's own reading exactly at
// (R_0, H_0). For the real container (R, H >> d) S, V / H and the corners shrink towards 0 and the
// reading towards phi_core; the correction is C = phi_Eq8(R, H) - phi_Eq8(R_0, H_0).
// Assumed, not modelled: the side-wall profile is the same at every height, and the surface layer
// is the same in the column as at the wall (what differs goes into K). Validated on settled beds of
// three simulated container sizes (tests/sim/wall_layer_test.cpp and _long_test.cpp, docs/twin.md).
#include <vector>

namespace rigtwin::model {

/// A bed's layer model, from its radial profile and its own Eq. 8 reading.
struct WallLayerModel {
  double radius_m = 0.0;        ///< R_0, the container the bed was measured in
  double bed_height_m = 0.0;    ///< H_0, its Eq. 8 bed height (mean gauge reading)
  double eq8_density = 0.0;     ///< its Eq. 8 reading
  double layer_m = 0.0;         ///< wall-layer thickness: shells nearer the wall than this are the layer
  double core_fraction = 0.0;   ///< phi_core: the shells beyond the layer, by volume
  std::vector<double> shell_lo_m, shell_hi_m, excess;  ///< the layer's shells (distance from the wall) and Delta_k
  double side_term = 0.0;       ///< S(R_0)
  double vertical_excess_m = 0.0;  ///< V (floor + surface, per unit floor area)
  double corner_excess_m2 = 0.0;   ///< K (per unit length of the rim)
};

/// What the model is built from: a container of radius `radius_m`; its profile (shell k from
/// `shell_lo_m[k]` to `shell_hi_m[k]` from the wall, solid fraction `fraction[k]`, out to the axis);
/// the solid of the column of radius radius_m - layer_m over every height; the bed's Eq. 8 reading
/// at its Eq. 8 height.
struct WallLayerInput {
  double radius_m = 0.0;
  std::vector<double> shell_lo_m, shell_hi_m, fraction;
  double layer_m = 0.0;
  double column_solid_m3 = 0.0;
  double bed_height_m = 0.0;
  double eq8_density = 0.0;
};
/// Throws InputError("wall_layer") when the layer leaves no core (layer_m >= radius_m), the shells
/// do not cover [0, R) in order, or a value is not finite.
[[nodiscard]] WallLayerModel wall_layer_model(const WallLayerInput& in);

/// S(R) for a container of radius R (>= the layer: InputError("wall_layer") otherwise).
[[nodiscard]] double side_wall_term(const WallLayerModel& m, double radius_m);

/// phi_Eq8 the model predicts for a container of radius R filled to H (H > 0).
[[nodiscard]] double mapped_eq8_density(const WallLayerModel& m, double radius_m, double bed_height_m);

}  // namespace rigtwin::model
