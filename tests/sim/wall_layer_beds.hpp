#pragma once
// Settled beds of one Gaussian powder (300 +- 30 um) in containers of several widths, measured
// for the container correction (wall_layer_test.cpp, wall_layer_long_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "rigtwin/model/wall_layer.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/radial_profile.hpp"

namespace rigtwin::sim::test {

inline constexpr double cD = 300e-6;  // mean diameter (m)

// N Gaussian spheres (300 +- 30 um) poured into a container of `diameters` mean diameters, settled.
inline std::string layer_scene(double diameters, int count) {
  return R"(
[scene]
name = "wall layer"
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
restitution = 0.3
friction = 0.3
[time_step]
fixed_s = 2e-6
[container]
diameter_m = )" + std::to_string(diameters * cD) + R"(
height_m = 0.03
[particles]
count = )" + std::to_string(count) + R"(
[particles.psd]
kind = "gaussian"
mean_m = 300e-6
std_m = 30e-6
[insertion]
method = "random"
seed = 11
solid_fraction = 0.25
[[stages]]
kind = "settle"
max_time_s = 0.1
check_interval_s = 0.01
[[stages]]
kind = "rest"
max_time_s = 0.01
check_interval_s = 0.005
[output]
)";
}

struct MeasuredBed {
  double radius_m = 0.0;
  BulkDensityResult eq8;
  RadialProfile profile;
  double whole_cylinder_solid_m3 = 0.0;
  double shell_solid_m3 = 0.0;
};

inline MeasuredBed settle_and_measure(double diameters, int count) {
  const SceneSpec spec = parse_scene(layer_scene(diameters, count), "layer.toml", std::filesystem::temp_directory_path());
  MeasuredBed b;
  b.radius_m = 0.5 * spec.container.diameter_m;
  RunOptions ro;
  ro.on_check = [&](const Simulation& s, const StageCheck& c) {
    if (c.stage_index + 1 != spec.stages.size()) return;
    const Measurements m = measure_bed(s, spec, c.mean_diameter_m);
    ASSERT_TRUE(m.bulk.has_value());
    b.eq8 = *m.bulk;
    b.profile = measure_radial_profile(s, spec, 2.0 * cD, 0.25 * cD);
    const SphereArrays a = sphere_arrays(s.particles());
    b.whole_cylinder_solid_m3 =
        solid_volume_in_region(a.span(), CylinderRegion{b.radius_m, b.profile.z_lo_m, b.profile.z_hi_m, 0.0, 0.0});
    b.shell_solid_m3 = 0.0;
    for (std::size_t k = 0; k < b.profile.fraction.size(); ++k) {
      const double ro_ = b.radius_m - b.profile.delta_lo_m(k), ri = b.radius_m - b.profile.delta_hi_m(k);
      b.shell_solid_m3 += b.profile.fraction[k] * std::numbers::pi * (ro_ * ro_ - ri * ri) * (b.profile.z_hi_m - b.profile.z_lo_m);
    }
  };
  (void)run_scene(spec, ro);
  return b;
}

inline model::WallLayerModel layer_model(const MeasuredBed& b) {
  return model::wall_layer_model(wall_layer_input(b.profile, 2.0 * cD, b.eq8));
}

}  // namespace rigtwin::sim::test
