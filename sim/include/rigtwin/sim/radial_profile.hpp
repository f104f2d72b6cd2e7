#pragma once
// The solid fraction of a bed in coaxial shells from the side wall inward (issue 14, "The
// container's size"): the wall layer that makes a narrow twin container read looser than the
// real one. Shell k holds the distances delta = R - rho from the wall in [k w, (k + 1) w), over
// the heights [z_lo, z_hi]; its solid volume is the exact volume of the spheres inside the
// cylinder of radius R - k w less that inside R - (k + 1) w (measure.hpp's analytic caps and
// lens quadrature, ~1e-12), so the shells add up to the whole cylinder's solid volume.
// Model of the mapping onto another container: model/wall_layer.hpp.
#include <cstddef>
#include <vector>

#include "rigtwin/model/wall_layer.hpp"
#include "rigtwin/sim/measure.hpp"

namespace rigtwin::sim {

struct RadialProfile {
  double container_radius_m = 0.0;
  double shell_width_m = 0.0;
  double z_lo_m = 0.0;
  double z_hi_m = 0.0;
  std::vector<double> fraction;  ///< shell k: delta from the wall in [k w, (k + 1) w); the last may be narrower
  /// The column clear of the side-wall layer: radius R - layer, every height above the floor
  /// (measure_radial_profile; 0 from radial_profile): its solid volume (m^3).
  double column_radius_m = 0.0;
  double column_solid_m3 = 0.0;
  /// Inner edge of shell k, as a distance from the wall (m).
  [[nodiscard]] double delta_lo_m(std::size_t k) const noexcept { return static_cast<double>(k) * shell_width_m; }
  /// Outer edge of shell k from the wall (the axis for the last shell).
  [[nodiscard]] double delta_hi_m(std::size_t k) const noexcept;
};

/// Profile of the spheres about the axis (axis_x_m, axis_y_m) in shells of `shell_width_m` from
/// the wall of radius `container_radius_m` to the axis, over [z_lo_m, z_hi_m]. Throws
/// InputError("radial_profile") for a radius, width or height range that is not > 0 and finite.
[[nodiscard]] RadialProfile radial_profile(const SphereSpan& spheres, double container_radius_m, double shell_width_m,
                                           double z_lo_m, double z_hi_m, double axis_x_m = 0.0, double axis_y_m = 0.0);

/// The layer model's input (model/wall_layer.hpp) from a profile of measure_radial_profile (its
/// column measured with the same layer) and the bed's Eq. 8 reading.
[[nodiscard]] model::WallLayerInput wall_layer_input(const RadialProfile& profile, double layer_m, const BulkDensityResult& eq8);

}  // namespace rigtwin::sim
