#include "rigtwin/model/wall_layer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {
namespace {

// Fraction of the disc of radius R between distances a and b from its rim.
double ring_share(double a, double b, double radius) {
  const double ro = radius - a, ri = std::max(radius - b, 0.0);
  return (ro * ro - ri * ri) / (radius * radius);
}

}  // namespace

WallLayerModel wall_layer_model(const WallLayerInput& in) {
  const double radius_m = in.radius_m, layer_m = in.layer_m, bed_height_m = in.bed_height_m, eq8_density = in.eq8_density;
  const std::vector<double>&shell_lo_m = in.shell_lo_m, &shell_hi_m = in.shell_hi_m, &fraction = in.fraction;
  const auto bad = [](const std::string& what) { return InputError("wall_layer", what); };
  if (!(std::isfinite(radius_m) && radius_m > 0.0)) throw bad("container radius must be > 0, got " + std::to_string(radius_m));
  if (!(std::isfinite(layer_m) && layer_m > 0.0 && layer_m < radius_m)) {
    throw bad("the wall layer (" + std::to_string(layer_m) + " m) must be > 0 and leave a core inside the radius " +
              std::to_string(radius_m) + " m");
  }
  if (!(std::isfinite(bed_height_m) && bed_height_m > 0.0) || !std::isfinite(eq8_density)) {
    throw bad("the bed's Eq. 8 height must be > 0 and its reading finite");
  }
  if (!(std::isfinite(in.column_solid_m3) && in.column_solid_m3 >= 0.0)) {
    throw bad("the column's solid volume must be finite and >= 0, got " + std::to_string(in.column_solid_m3));
  }
  const std::size_t n = fraction.size();
  if (n == 0 || shell_lo_m.size() != n || shell_hi_m.size() != n) throw bad("the profile needs one edge pair per shell");
  double edge = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(shell_lo_m[k] - edge) > 1e-9 * radius_m || !(shell_hi_m[k] > shell_lo_m[k]) || !std::isfinite(fraction[k])) {
      throw bad("shell " + std::to_string(k) + " must start where the last ended and hold a finite fraction");
    }
    edge = shell_hi_m[k];
  }
  if (std::abs(edge - radius_m) > 1e-9 * radius_m) throw bad("the shells must reach the axis");

  WallLayerModel m;
  m.radius_m = radius_m;
  m.bed_height_m = bed_height_m;
  m.eq8_density = eq8_density;
  m.layer_m = layer_m;
  // The core: every shell whose inner edge lies at or beyond the layer, weighted by its volume.
  double core_solid = 0.0, core_share = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (shell_lo_m[k] < layer_m * (1.0 - 1e-9)) continue;
    const double w = ring_share(shell_lo_m[k], shell_hi_m[k], radius_m);
    core_solid += fraction[k] * w;
    core_share += w;
  }
  if (!(core_share > 0.0)) throw bad("no shell lies beyond the wall layer of " + std::to_string(layer_m) + " m");
  m.core_fraction = core_solid / core_share;
  for (std::size_t k = 0; k < n && shell_lo_m[k] < layer_m * (1.0 - 1e-9); ++k) {
    m.shell_lo_m.push_back(shell_lo_m[k]);
    m.shell_hi_m.push_back(shell_hi_m[k]);
    m.excess.push_back(fraction[k] - m.core_fraction);
  }
  m.side_term = side_wall_term(m, radius_m);
  const double rc = radius_m - layer_m;
  m.vertical_excess_m = in.column_solid_m3 / (std::numbers::pi * rc * rc) - m.core_fraction * bed_height_m;
  // The rest of the bed's own reading, per unit rim length: phi - core - S - V/H = 2 K / (R H).
  m.corner_excess_m2 =
      0.5 * radius_m * bed_height_m * (eq8_density - m.core_fraction - m.side_term - m.vertical_excess_m / bed_height_m);
  return m;
}

double side_wall_term(const WallLayerModel& m, double radius_m) {
  if (!(std::isfinite(radius_m) && radius_m > m.layer_m)) {
    throw InputError("wall_layer", "a container of radius " + std::to_string(radius_m) + " m holds no core beside a " +
                                       std::to_string(m.layer_m) + " m wall layer");
  }
  double s = 0.0;
  for (std::size_t k = 0; k < m.excess.size(); ++k) s += m.excess[k] * ring_share(m.shell_lo_m[k], m.shell_hi_m[k], radius_m);
  return s;
}

double mapped_eq8_density(const WallLayerModel& m, double radius_m, double bed_height_m) {
  if (!(std::isfinite(bed_height_m) && bed_height_m > 0.0)) {
    throw InputError("wall_layer", "the bed height must be > 0, got " + std::to_string(bed_height_m));
  }
  return m.core_fraction + side_wall_term(m, radius_m) + m.vertical_excess_m / bed_height_m +
         2.0 * m.corner_excess_m2 / (radius_m * bed_height_m);
}

}  // namespace rigtwin::model
