// The material catalogue: the paper's 316L set and the documented reference values.
#include "rigtwin/model/material.hpp"

#include <gtest/gtest.h>

#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {
namespace {

TEST(Material, PaperValuesFor316L) {
  // Seed paper Sec. 4.1: 7.98 g/cm^3; sliding 0.3 / rolling 0.015 (reversed reading, see
  // reference-physics.md); Y 193 GPa, nu 0.3 (reference-physics.md).
  const Material& m = find_material("316L");
  EXPECT_EQ(m.density_kg_m3, 7980.0);
  EXPECT_EQ(m.youngs_modulus_pa, 193e9);
  EXPECT_EQ(m.poisson_ratio, 0.3);
  EXPECT_EQ(m.friction, 0.3);
  EXPECT_EQ(m.rolling_friction, 0.015);
  EXPECT_NEAR(m.shear_modulus_pa(), 193e9 / 2.6, 1.0);
}

TEST(Material, ReferenceValuesForOtherPowders) {
  EXPECT_EQ(find_material("iron").density_kg_m3, 7870.0);
  const Material& ti = find_material("ti-6al-4v");  // case-insensitive
  EXPECT_EQ(ti.density_kg_m3, 4430.0);
  EXPECT_EQ(ti.youngs_modulus_pa, 114e9);
  EXPECT_EQ(ti.surface_energy_j_m2, 0.1e-3);  // Meier et al. 2019
  EXPECT_EQ(find_material("GLASS").restitution, 0.97);  // Foerster et al. 1994
}

TEST(Material, EveryEntryIsPhysicalAndSourced) {
  ASSERT_GE(material_catalogue().size(), 5U);
  for (const Material& m : material_catalogue()) {
    SCOPED_TRACE(std::string(m.name));
    EXPECT_GT(m.density_kg_m3, 1000.0);
    EXPECT_GT(m.youngs_modulus_pa, 1e9);
    EXPECT_GT(m.poisson_ratio, 0.0);
    EXPECT_LT(m.poisson_ratio, 0.5);
    EXPECT_GE(m.surface_energy_j_m2, 0.0);
    EXPECT_GT(m.friction, m.rolling_friction);
    EXPECT_GT(m.restitution, 0.0);
    EXPECT_LE(m.restitution, 1.0);
    EXPECT_GT(m.source.size(), 20U);
  }
}

TEST(Material, UnknownNameListsTheKnownOnes) {
  try {
    (void)find_material("unobtainium");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "material");
    EXPECT_NE(std::string(e.what()).find("316L"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigtwin::model
