// The container correction (model/wall_layer.hpp, sim/radial_profile.hpp; issue 14 "The
// container's size"), validated on two simulated containers: beds of the same Gaussian powder
// poured to about the same height in containers of 10 and 20 mean diameters. The layer model of
// the narrow bed, mapped onto the wide container's radius and bed height, must predict the wide
// bed's own Eq. 8 reading better than the narrow bed's raw reading does, and within 0.01 (the
// wide bed's gauge scatter, ~0.003, and the narrow core's finite sample, ~0.005, both 1 sigma:
// see docs/twin.md "The container's size" for the measured values). Also: the shells of the
// profile add up to the solid of the whole cylinder (exact volumes), and the model reproduces
// the bed's own reading at its own geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/wall_layer.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/radial_profile.hpp"
#include "wall_layer_beds.hpp"

namespace rigtwin::sim {
namespace {

using test::cD;
using test::layer_model;
using test::MeasuredBed;
using test::settle_and_measure;

TEST(WallLayer, NarrowBedMappedOntoTheWideContainerPredictsItsEq8Reading) {
  // ~10 d of bed in both: 700 spheres in 10 d, 2800 in 20 d.
  const MeasuredBed narrow = settle_and_measure(10.0, 700);
  const MeasuredBed wide = settle_and_measure(20.0, 2800);
  ASSERT_FALSE(narrow.profile.fraction.empty());
  ASSERT_FALSE(wide.profile.fraction.empty());
  EXPECT_NEAR(narrow.shell_solid_m3 / narrow.whole_cylinder_solid_m3, 1.0, 1e-9) << "the shells add up to the cylinder";

  const model::WallLayerModel m = layer_model(narrow);
  EXPECT_NEAR(model::mapped_eq8_density(m, narrow.radius_m, narrow.eq8.mean_height_m), narrow.eq8.packing_density, 1e-12)
      << "the model reproduces the bed's own reading";
  EXPECT_LT(m.side_term, 0.0) << "the side-wall layer is looser than the core";

  const double mapped = model::mapped_eq8_density(m, wide.radius_m, wide.eq8.mean_height_m);
  const double raw_gap = std::abs(narrow.eq8.packing_density - wide.eq8.packing_density);
  const double mapped_gap = std::abs(mapped - wide.eq8.packing_density);
  std::printf("narrow: Eq. 8 %.4f (H %.2f d), core %.4f, side %.4f, vertical %.3f d; wide: Eq. 8 %.4f +- %.4f (H %.2f d), "
              "core %.4f; narrow mapped onto wide %.4f\n",
              narrow.eq8.packing_density, narrow.eq8.mean_height_m / cD, m.core_fraction, m.side_term,
              m.vertical_excess_m / cD, wide.eq8.packing_density, wide.eq8.standard_uncertainty,
              wide.eq8.mean_height_m / cD, layer_model(wide).core_fraction, mapped);
  EXPECT_LT(mapped_gap, 0.01);
  EXPECT_LT(mapped_gap, 0.5 * raw_gap) << "the mapping must do better than the raw narrow reading";
}

TEST(WallLayer, BadProfilesAndGeometriesAreRefusedNamingTheModel) {
  const model::WallLayerInput good{2.0, {0.0, 1.0}, {1.0, 2.0}, {0.5, 0.6}, 1.0, 1.7, 1.0, 0.55};
  auto with = [&](auto change) {
    model::WallLayerInput in = good;
    change(in);
    return in;
  };
  EXPECT_THROW((void)model::wall_layer_model(with([](auto& in) { in.layer_m = 2.0; })), rigtwin::InputError) << "no core";
  EXPECT_THROW((void)model::wall_layer_model(with([](auto& in) { in.shell_hi_m = {1.0, 1.5}; })), rigtwin::InputError)
      << "shells short of the axis";
  EXPECT_THROW((void)model::wall_layer_model(with([](auto& in) { in.fraction = {0.5, NAN}; })), rigtwin::InputError);
  EXPECT_THROW((void)model::wall_layer_model(with([](auto& in) { in.column_solid_m3 = -1.0; })), rigtwin::InputError);
  const model::WallLayerModel m = model::wall_layer_model(good);
  EXPECT_DOUBLE_EQ(m.core_fraction, 0.6);
  // The model reproduces the bed's own reading at its own geometry, whatever the split.
  EXPECT_NEAR(model::mapped_eq8_density(m, 2.0, 1.0), 0.55, 1e-15);
  EXPECT_THROW((void)model::mapped_eq8_density(m, 0.5, 1.0), rigtwin::InputError) << "a container inside the layer";
  try {
    (void)radial_profile(SphereSpan{}, 1.0, 0.0, 0.0, 1.0);
    FAIL() << "a zero shell width must be refused";
  } catch (const rigtwin::InputError& e) {
    EXPECT_EQ(e.where(), "radial_profile");
  }
}

}  // namespace
}  // namespace rigtwin::sim
