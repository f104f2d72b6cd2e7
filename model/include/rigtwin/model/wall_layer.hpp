#pragma once
// Mapping a bed's Eq. 8 reading from the container it was simulated in onto another one (issue
// 14, "The container's size"). The twin's container is scaled down to ~20 particle radii, so the
// loose layers along its side wall, its floor and its free surface weigh several times more in
// its Eq. 8 reading than in the real container. The model is layers that keep their thickness in
// particle diameters when the container changes:
//   phi_Eq8(R, H) = phi_core + S(R) + V / H,
//   S(R) = sum_k Delta_k [(R - a_k)^2 - (R - b_k)^2] / R^2     (side-wall layer, shells a_k..b_k
//          from the wall, Delta_k = phi_k - phi_core for the shells inside the layer, 0 beyond),
//   V    = H_0 (phi_Eq8(R_0, H_0) - phi_core - S(R_0))         (floor + free surface + corners).
// phi_core and Delta_k come from the radial profile of the bed at heights clear of the floor
// and surface layers (sim/radial_profile.hpp); V is what is left of the bed's own reading, so the
// model reproduces it exactly at (R_0, H_0) and carries V as an excess per unit floor area
// (a length), the way a layer of fixed thickness does. For the real container (R, H >> d) S and
// V / H shrink towards 0 and the reading towards phi_core: the correction is
//   C = phi_Eq8(R, H) - phi_Eq8(R_0, H_0).
// Assumed, not modelled: the wall layer's profile is the same at every height (so that a profile
// over the middle heights stands for the whole wall), and the corners (floor x wall, surface x wall)
// scale as the floor does (they scale as 1/(R H), a second-order term). Validated on settled beds
// of two simulated container sizes (tests/twin/wall_layer_test.cpp, docs/twin.md).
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
  double vertical_excess_m = 0.0;  ///< V
};

/// Builds the model from a profile (shell k from `shell_lo_m[k]` to `shell_hi_m[k]` from the wall,
/// solid fraction `fraction[k]`, out to the axis) of a container of radius `radius_m`, and the
/// bed's Eq. 8 reading at height `bed_height_m`. Throws InputError("wall_layer") when the layer
/// leaves no core (layer_m >= radius_m), the shells do not cover [0, R) in order, or a value is not
/// finite.
[[nodiscard]] WallLayerModel wall_layer_model(double radius_m, const std::vector<double>& shell_lo_m,
                                              const std::vector<double>& shell_hi_m, const std::vector<double>& fraction,
                                              double layer_m, double bed_height_m, double eq8_density);

/// S(R) for a container of radius R (>= the layer: InputError("wall_layer") otherwise).
[[nodiscard]] double side_wall_term(const WallLayerModel& m, double radius_m);

/// phi_Eq8 the model predicts for a container of radius R filled to H (H > 0).
[[nodiscard]] double mapped_eq8_density(const WallLayerModel& m, double radius_m, double bed_height_m);

}  // namespace rigtwin::model
