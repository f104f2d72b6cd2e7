// The container correction (docs/twin.md "The container's size") over a wider span of sizes
// (label long, ~4 min): the beds of 10 d and 20 d mapped onto a 40 d container (11 000 spheres,
// the same powder and height) predict its Eq. 8 reading better than their raw readings, within
// 0.015 (about 3 combined u: the 40 d bed's gauge u 0.003 and the source cores' finite samples,
// ~0.004). Measured (docs/twin.md): 0.0094 and 0.0101 under the 40 d reading, against raw gaps
// of 0.033 and 0.018; the model's u (twin/run.hpp cWallLayerModelU) is set from these.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wall_layer_beds.hpp"

namespace rigtwin::sim {
namespace {

TEST(WallLayerLong, NarrowBedsMappedOntoA40DiameterContainer) {
  const test::MeasuredBed wide = test::settle_and_measure(40.0, 11200);
  ASSERT_FALSE(wide.profile.fraction.empty());
  for (const auto& [diameters, count] : {std::pair{10.0, 700}, std::pair{20.0, 2800}}) {
    const test::MeasuredBed narrow = test::settle_and_measure(diameters, count);
    const model::WallLayerModel m = test::layer_model(narrow);
    const double mapped = model::mapped_eq8_density(m, wide.radius_m, wide.eq8.mean_height_m);
    std::printf("%g d: Eq. 8 %.4f core %.4f -> mapped onto 40 d %.4f; 40 d: Eq. 8 %.4f +- %.4f core %.4f (H %.2f d)\n",
                diameters, narrow.eq8.packing_density, m.core_fraction, mapped, wide.eq8.packing_density,
                wide.eq8.standard_uncertainty, test::layer_model(wide).core_fraction, wide.eq8.mean_height_m / test::cD);
    EXPECT_LT(std::abs(mapped - wide.eq8.packing_density), 0.015) << diameters << " d";
    EXPECT_LT(std::abs(mapped - wide.eq8.packing_density), std::abs(narrow.eq8.packing_density - wide.eq8.packing_density))
        << diameters << " d";
  }
}

}  // namespace
}  // namespace rigtwin::sim
