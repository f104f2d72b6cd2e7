// Packing density (seed paper Eq. 8) and its GUM uncertainty against a hand calculation.
#include "rigtwin/model/density.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {
namespace {

DensityInput worked_example() {
  DensityInput in;
  in.powder_mass_kg = 0.5;               // 500.00 g of iron powder
  in.particle_density_kg_m3 = 7870.0;
  in.container_diameter_m = 0.050;       // 50 mm
  in.heights_m = {40.1e-3, 39.8e-3, 40.3e-3, 40.0e-3, 39.9e-3,
                  40.2e-3, 40.0e-3, 39.7e-3, 40.4e-3, 39.6e-3};
  in.balance_resolution_kg = 0.01e-3;    // 0.01 g
  in.diameter_tolerance_m = 0.05e-3;     // +- 0.05 mm
  return in;
}

TEST(Density, Eq8AndUncertaintyAgainstHandCalculation) {
  // Hand calculation:
  //   H   = 400.0 mm / 10 = 40.0 mm
  //   V_c = pi (0.05 m)^2 / 4 * 0.04 m = 7.853982e-5 m^3
  //   V_p = 0.5 kg / 7870 kg/m^3      = 6.353240e-5 m^3
  //   rho = V_p / V_c                 = 0.8089197
  //   bulk = 0.5 / V_c                = 6366.198 kg/m^3
  // Heights: deviations .1 -.2 .3 0 -.1 .2 0 -.3 .4 -.4 mm, sum of squares 0.60 mm^2,
  //   s = sqrt(0.60 / 9) = 0.2581989 mm, u(H) = s / sqrt(10) = 0.0816497 mm,
  //   u(H)/H = 2.041241e-3.
  // Balance: u(m) = 0.01 g / sqrt(12) = 2.886751e-3 g, u(m)/m = 5.773503e-6.
  // Diameter: u(D) = 0.05 mm / sqrt(3) = 0.02886751 mm, sensitivity 2: 2 u(D)/D = 1.154701e-3.
  // Combined: sqrt(2.041241e-3^2 + 5.773503e-6^2 + 1.154701e-3^2) = 2.345215e-3,
  //   u(rho) = 0.8089197 * 2.345215e-3 = 1.897091e-3.
  const DensityResult r = packing_density(worked_example());
  EXPECT_NEAR(r.mean_height_m, 40.0e-3, 1e-15);
  EXPECT_NEAR(r.height_std_m, 0.2581989e-3, 1e-10);
  EXPECT_NEAR(r.container_volume_m3, 7.853982e-5, 1e-11);
  EXPECT_NEAR(r.packing_density, 0.8089197, 1e-7);
  EXPECT_NEAR(r.bulk_density_kg_m3, 6366.198, 1e-3);
  EXPECT_NEAR(r.rel_u_height, 2.041241e-3, 1e-9);
  EXPECT_NEAR(r.rel_u_mass, 5.773503e-6, 1e-12);
  EXPECT_NEAR(r.rel_u_diameter, 1.154701e-3, 1e-9);
  EXPECT_EQ(r.rel_u_particle_density, 0.0);
  EXPECT_NEAR(r.standard_uncertainty, 1.897091e-3, 1e-9);
}

TEST(Density, ParticleDensityUncertaintyAddsInQuadrature) {
  DensityInput in = worked_example();
  in.particle_density_uncertainty_kg_m3 = 78.7;  // 1 %
  const DensityResult r = packing_density(in);
  EXPECT_NEAR(r.rel_u_particle_density, 0.01, 1e-15);
  EXPECT_NEAR(r.standard_uncertainty, 0.8089197 * std::sqrt(2.345215e-3 * 2.345215e-3 + 1e-4), 1e-8);
}

TEST(Density, EqualHeightsLeaveOnlyTypeB) {
  DensityInput in = worked_example();
  in.heights_m.assign(10, 40.0e-3);
  const DensityResult r = packing_density(in);
  EXPECT_NEAR(r.rel_u_height, 0.0, 1e-15);  // the mean of ten 40 mm readings rounds
  const double rel_m = 0.01e-3 / std::sqrt(12.0) / 0.5;
  const double rel_d = 2.0 * 0.05e-3 / std::sqrt(3.0) / 0.050;
  EXPECT_NEAR(r.standard_uncertainty, r.packing_density * std::hypot(rel_m, rel_d), 1e-12);
}

void expect_error(const DensityInput& in, const std::string& where, const std::string& fragment = "") {
  try {
    (void)packing_density(in);
    FAIL() << "expected InputError at " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where);
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(Density, BadInputNamesTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DensityInput in = worked_example();
  in.powder_mass_kg = -0.1;
  expect_error(in, "powder_mass", "got -0.1");
  in = worked_example();
  in.powder_mass_kg = nan;
  expect_error(in, "powder_mass");
  in = worked_example();
  in.particle_density_kg_m3 = 0.0;
  expect_error(in, "particle_density");
  in = worked_example();
  in.container_diameter_m = -0.05;
  expect_error(in, "container_diameter");
  in = worked_example();
  in.heights_m[3] = 0.0;
  expect_error(in, "heights[3]");
  in = worked_example();
  in.heights_m[9] = -1e-3;
  expect_error(in, "heights[9]");
  in = worked_example();
  in.heights_m[0] = nan;
  expect_error(in, "heights[0]");
  in = worked_example();
  in.heights_m.resize(7);
  expect_error(in, "heights", "expected at least 10 readings, got 7");
  in = worked_example();
  in.balance_resolution_kg = -1e-5;
  expect_error(in, "balance_resolution");
  in = worked_example();
  in.diameter_tolerance_m = nan;
  expect_error(in, "diameter_tolerance");
}

TEST(Density, RequiredHeightsIsTheRigsProtocol) {
  DensityInput in = worked_example();
  in.heights_m.resize(6);
  in.required_heights = 6;
  EXPECT_NO_THROW((void)packing_density(in));
  in.required_heights = 12;
  expect_error(in, "heights", "expected at least 12 readings, got 6");
  in.required_heights = 1;  // a spread still needs two
  in.heights_m.resize(1);
  expect_error(in, "heights", "expected at least 2 readings, got 1");
}

}  // namespace
}  // namespace rigtwin::model
