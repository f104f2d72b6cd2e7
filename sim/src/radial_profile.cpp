#include "rigtwin/sim/radial_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::sim {

double RadialProfile::delta_hi_m(std::size_t k) const noexcept {
  return std::min(static_cast<double>(k + 1) * shell_width_m, container_radius_m);
}

RadialProfile radial_profile(const SphereSpan& spheres, double container_radius_m, double shell_width_m, double z_lo_m,
                             double z_hi_m, double axis_x_m, double axis_y_m) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(container_radius_m) || !positive(shell_width_m) || !(std::isfinite(z_lo_m) && std::isfinite(z_hi_m)) ||
      !(z_hi_m > z_lo_m)) {
    throw InputError("radial_profile", "expected a container radius, shell width and height range > 0, got R = " +
                                           std::to_string(container_radius_m) + " m, w = " + std::to_string(shell_width_m) +
                                           " m, z in [" + std::to_string(z_lo_m) + ", " + std::to_string(z_hi_m) + "] m");
  }
  RadialProfile p{container_radius_m, shell_width_m, z_lo_m, z_hi_m, {}};
  const auto shells = static_cast<std::size_t>(std::ceil(container_radius_m / shell_width_m - 1e-9));
  // Solid inside the cylinder of radius R - k w, k = 0 .. shells (radius 0: nothing).
  std::vector<double> inside(shells + 1, 0.0);
  for (std::size_t k = 0; k < shells; ++k) {
    const CylinderRegion c{container_radius_m - p.delta_lo_m(k), z_lo_m, z_hi_m, axis_x_m, axis_y_m};
    inside[k] = solid_volume_in_region(spheres, c);
  }
  const double h = z_hi_m - z_lo_m;
  for (std::size_t k = 0; k < shells; ++k) {
    const double ro = container_radius_m - p.delta_lo_m(k), ri = container_radius_m - p.delta_hi_m(k);
    const double shell_volume = std::numbers::pi * (ro * ro - ri * ri) * h;
    p.fraction.push_back((inside[k] - inside[k + 1]) / shell_volume);
  }
  return p;
}

model::WallLayerInput wall_layer_input(const RadialProfile& p, double layer_m, const BulkDensityResult& eq8) {
  model::WallLayerInput in;
  in.radius_m = p.container_radius_m;
  for (std::size_t k = 0; k < p.fraction.size(); ++k) {
    in.shell_lo_m.push_back(p.delta_lo_m(k));
    in.shell_hi_m.push_back(p.delta_hi_m(k));
  }
  in.fraction = p.fraction;
  in.layer_m = layer_m;
  in.column_solid_m3 = p.column_solid_m3;
  in.bed_height_m = eq8.mean_height_m;
  in.eq8_density = eq8.packing_density;
  return in;
}

}  // namespace rigtwin::sim
