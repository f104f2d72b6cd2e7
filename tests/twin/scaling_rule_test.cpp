// The twin's scaling rule, plan_twin_bed (docs/twin.md "Scaling rule"): pure, no database. The
// expected values are computed here from the inputs, not read back from the plan.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "rigtwin/model/material.hpp"
#include "rigtwin/model/measuring_positions.hpp"
#include "rigtwin/sim/timestep.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/scene.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

using test::cLabContainer_m;
using test::cLabDiameter_m;
using test::cLabFill_m;
using test::lab_container;
using test::lab_powder;

constexpr double cPi = std::numbers::pi;
constexpr double cPhi = 0.55;  // Eq. 8 packing density before vibration of the small lab

/// n_real = phi (pi/4) D^2 H / <pi d^3 / 6> for a mono powder of diameter d.
double real_count_mono(double phi, double diameter_m, double fill_m, double d_m) {
  return phi * cPi / 4.0 * diameter_m * diameter_m * fill_m / (cPi / 6.0 * d_m * d_m * d_m);
}

bool has_note(const TwinBed& b, const std::string& fragment) {
  for (const auto& n : b.notes)
    if (n.find(fragment) != std::string::npos) return true;
  return false;
}

TwinOptions with_target(std::int64_t n) {
  TwinOptions o;
  o.target_particles = n;
  return o;
}

/// Runs `f`, expects a TwinError with `subject` whose message contains `fragment`.
template <class F>
void expect_refusal(F&& f, Subject subject, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no TwinError thrown (expected subject " << to_string(subject) << ")";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), subject) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << "message: " << e.message();
    EXPECT_EQ(e.where(), to_string(subject));
  }
}

// (a) Paper Sec. 4.1: the inner diameter holds at least 20 mean particle radii. 150 particles
// would need s = (150 / 2.75e5)^(1/3) = 0.082 (2.45 mm = 16 radii); the rule raises s to
// 10 d / D = 0.1 and says so.
TEST(TwinScalingRule, InnerDiameterNeverDropsBelowTwentyMeanRadii) {
  const TwinBed b = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, with_target(150));
  const double wanted_s = std::cbrt(150.0 / real_count_mono(cPhi, cLabContainer_m, cLabFill_m, cLabDiameter_m));
  ASSERT_LT(wanted_s * cLabContainer_m, 10.0 * cLabDiameter_m) << "the case must hit the limit";
  // The mean is summed over a 20 000-particle sample: exact to rounding (~1e-12 relative).
  EXPECT_NEAR(b.d_mean_m, cLabDiameter_m, 1e-9 * cLabDiameter_m);
  EXPECT_NEAR(b.scale, 10.0 * cLabDiameter_m / cLabContainer_m, 1e-9);
  EXPECT_GE(b.diameter_m / (0.5 * b.d_mean_m), 20.0 * (1.0 - 1e-12));
  EXPECT_TRUE(has_note(b, "scale raised")) << "no note says the scale was raised";
  EXPECT_TRUE(has_note(b, "Sec. 4.1"));

  // A target the container allows: s follows the target, no such note.
  const TwinBed big = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, with_target(5000));
  EXPECT_GT(big.diameter_m / (0.5 * big.d_mean_m), 20.0);
  EXPECT_FALSE(has_note(big, "scale raised"));
  // A stricter wall limit (40 radii) moves the floor with it.
  TwinOptions strict = with_target(150);
  strict.min_radii_across = 40.0;
  const TwinBed s40 = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, strict);
  EXPECT_NEAR(s40.diameter_m, 20.0 * cLabDiameter_m, 1e-9 * 20.0 * cLabDiameter_m);
}

// (b) N = n_real s^3, n_real = phi (pi/4) D^2 H / <pi d^3/6>, to the particle; at the wall
// limit N = 1500 phi H / D whatever the target (docs/twin.md).
TEST(TwinScalingRule, ParticleCountFollowsRealCountTimesScaleCubed) {
  struct Case {
    double diameter_m, fill_m, phi;
    std::int64_t target;
  };
  for (const Case& k : {Case{30e-3, 10e-3, 0.55, 150}, Case{30e-3, 10e-3, 0.55, 5000}, Case{30e-3, 20e-3, 0.60, 300},
                        Case{50e-3, 12e-3, 0.58, 2000}, Case{40e-3, 5e-3, 0.50, 50}}) {
    db::Container c = lab_container();
    c.inner_diameter_m = k.diameter_m;
    const TwinBed b = plan_twin_bed(lab_powder(), c, k.fill_m, k.phi, with_target(k.target));
    const double n_real = real_count_mono(k.phi, k.diameter_m, k.fill_m, cLabDiameter_m);
    const double s_target = std::cbrt(static_cast<double>(k.target) / n_real);
    const double s_limit = 10.0 * cLabDiameter_m / k.diameter_m;
    const double s = std::min(1.0, std::max(s_target, s_limit));
    SCOPED_TRACE(::testing::Message() << "D " << k.diameter_m << " H " << k.fill_m << " phi " << k.phi << " target "
                                      << k.target);
    EXPECT_NEAR(b.scale, s, 1e-9 * s);  // the plan's mean d is summed over a sample: ~1e-12 off
    EXPECT_NEAR(static_cast<double>(b.particle_count), n_real * s * s * s, 1.0);
    EXPECT_NEAR(b.diameter_m, s * k.diameter_m, 1e-9 * s * k.diameter_m);
    EXPECT_NEAR(b.fill_height_m, s * k.fill_m, 1e-9 * s * k.fill_m);
    if (s_target < s_limit) {
      EXPECT_NEAR(static_cast<double>(b.particle_count), 1500.0 * k.phi * k.fill_m / k.diameter_m, 1.0);
    } else {
      EXPECT_NEAR(static_cast<double>(b.particle_count), static_cast<double>(k.target), 1.0);
    }
  }
}

// (c) The paper's measuring positions A, B, C (5, 14, 23 mm, Sec. 2.4 / 4.1) scale with the bed.
TEST(TwinScalingRule, MeasuringPositionsAreScaledPaperHeights) {
  for (const std::int64_t target : {150, 3000}) {
    const TwinBed b = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, with_target(target));
    ASSERT_EQ(b.slab_heights_m.size(), 3u);
    const double paper_mm[3] = {5.0, 14.0, 23.0};
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(model::cPaperPositionHeights_m[i], paper_mm[i] * 1e-3);
      EXPECT_NEAR(b.slab_heights_m[i], b.scale * paper_mm[i] * 1e-3, 1e-12 * paper_mm[i] * 1e-3) << "position " << "ABC"[i];
    }
  }
}

// (d) The softened modulus: the Rayleigh time of the smallest particle is dt / 0.25
// (docs/twin.md: t_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766)), and never stiffer than the
// catalogue's. Mono (smallest = 300 um) and Gaussian (smallest = mean - 3 sd = 210 um).
TEST(TwinScalingRule, SoftenedModulusFitsTimeStepToQuarterRayleighTime) {
  const model::Material& m316 = model::find_material("316L");
  db::Powder gauss = lab_powder();
  gauss.psd_kind = db::PsdKind::gaussian;
  gauss.psd_mean_m = 300e-6;
  gauss.psd_std_m = 30e-6;
  struct Case {
    db::Powder powder;
    double d_min_m;
  };
  for (const Case& k : {Case{lab_powder(), 300e-6}, Case{gauss, 210e-6}}) {
    for (const double dt : {2e-6, 1e-6}) {
      TwinOptions o = with_target(150);
      o.dt_s = dt;
      const TwinBed b = plan_twin_bed(k.powder, lab_container(), cLabFill_m, cPhi, o);
      SCOPED_TRACE(::testing::Message() << db::to_string(k.powder.psd_kind) << " dt " << dt);
      EXPECT_NEAR(b.d_min_m, k.d_min_m, 1e-12);
      EXPECT_DOUBLE_EQ(b.youngs_modulus_real_pa, m316.youngs_modulus_pa);
      const double t_r = sim::rayleigh_time(0.5 * k.d_min_m, k.powder.particle_density_kg_m3, b.youngs_modulus_pa,
                                            m316.poisson_ratio);
      EXPECT_NEAR(t_r, dt / 0.25, 1e-12 * dt / 0.25);
      EXPECT_LT(b.youngs_modulus_pa, m316.youngs_modulus_pa);
      EXPECT_TRUE(has_note(b, "softened"));
    }
  }
  // dt = 10 ns: the catalogue's 193 GPa already gives t_R = 0.17 us > 4 dt; the fit would be
  // stiffer, so the catalogue's modulus (and surface energy) is kept and nothing is softened.
  TwinOptions fine = with_target(150);
  fine.dt_s = 1e-8;
  const TwinBed b = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, fine);
  ASSERT_GT(sim::rayleigh_time(0.5 * cLabDiameter_m, 7980.0, m316.youngs_modulus_pa, m316.poisson_ratio),
            fine.dt_s / 0.25);
  EXPECT_EQ(b.youngs_modulus_pa, m316.youngs_modulus_pa);
  EXPECT_EQ(b.surface_energy_j_m2, m316.surface_energy_j_m2);
  EXPECT_FALSE(has_note(b, "softened"));
}

// (e) gamma_twin = gamma (Y_twin / Y)^(2/5), so the JKR pull-off stays comparable (docs/twin.md
// "Scaling rule"; the source cites reference-physics.md "Adhesion"). 316L has gamma = 0.1 mJ/m2
// (model/src/material.cpp); a base scene's material (gamma = 50 mJ/m2, Y = 70 GPa) replaces it.
TEST(TwinScalingRule, SurfaceEnergyScalesWithModulusToTheTwoFifths) {
  const model::Material& m316 = model::find_material("316L");
  ASSERT_GT(m316.surface_energy_j_m2, 0.0);
  const TwinBed b = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, with_target(150));
  const double expected = m316.surface_energy_j_m2 * std::pow(b.youngs_modulus_pa / m316.youngs_modulus_pa, 0.4);
  EXPECT_NEAR(b.surface_energy_j_m2, expected, 1e-12 * expected);
  EXPECT_LT(b.surface_energy_j_m2, 0.5 * m316.surface_energy_j_m2);  // Y falls ~1e-4: gamma ~ 0.03x

  TwinOptions o = with_target(150);
  sim::SceneSpec base;
  sim::MaterialProps glassy;
  glassy.name = "sticky";
  glassy.youngs_modulus_pa = 70e9;
  glassy.poisson_ratio = 0.22;
  glassy.surface_energy_j_m2 = 0.05;
  base.materials.push_back(glassy);
  o.base = base;
  const TwinBed bb = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o);
  EXPECT_DOUBLE_EQ(bb.youngs_modulus_real_pa, 70e9);
  const double t_r = sim::rayleigh_time(0.5 * cLabDiameter_m, 7980.0, bb.youngs_modulus_pa, 0.22);
  EXPECT_NEAR(t_r, bb.dt_s / 0.25, 1e-12 * bb.dt_s / 0.25);
  const double expected_base = 0.05 * std::pow(bb.youngs_modulus_pa / 70e9, 0.4);
  EXPECT_NEAR(bb.surface_energy_j_m2, expected_base, 1e-12 * expected_base);
  // A base scene with its own fixed step: the runs take that step, and the modulus is softened
  // for it, not for --dt-s (a finer step would otherwise run a needlessly soft bed).
  o.base->time_step.fixed_s = 0.5e-6;
  const TwinBed bs = plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o);
  EXPECT_DOUBLE_EQ(twin_time_step_s(o), 0.5e-6);
  const double t_rs = sim::rayleigh_time(0.5 * cLabDiameter_m, 7980.0, bs.youngs_modulus_pa, 0.22);
  EXPECT_NEAR(t_rs, 0.5e-6 / 0.25, 1e-12 * 0.5e-6 / 0.25);
}

// (f) Refusals name what does not fit (docs/twin.md "Refused with a message naming ...").
// (f) The step rule (scene.hpp twin_step_rule_s): dt = cStepTravel r_min / v, v the fall from
// the insertion's top (h = H_fill phi / 0.2) or 0.1 m/s, whichever is larger. With the modulus
// softened to 0.25 t_R of r_min, Hertz gives the same impact overlap xi / r_min for the same
// v dt / r_min, so the rule holds that group fixed for every powder: checked here for the lab's
// 300 um powder (falling at 0.23 m/s) and a 30 um one (its twin 10x smaller: the 0.1 m/s floor),
// against the Hertz peak overlap of two smallest particles meeting at v (timestep.hpp).
TEST(TwinScalingRule, StepRuleKeepsTheImpactOverlapOfTheSmallestParticleFixed) {
  db::Powder fine = lab_powder();
  fine.psd_diameter_m = 30e-6;
  std::vector<double> overlap_over_r;
  for (const db::Powder& p : {lab_powder(), fine}) {
    const TwinBed b = plan_twin_bed(p, lab_container(), cLabFill_m, cPhi, with_target(150));
    const double fall = b.fill_height_m * cPhi / cInsertionSolidFraction;
    const double v = std::max(std::sqrt(2.0 * 9.81 * fall), cStepRuleMinSpeed_m_s);
    const double r_min = 0.5 * b.d_min_m;
    SCOPED_TRACE(::testing::Message() << "d " << b.d_min_m << " dt " << b.dt_s << " v " << v);
    EXPECT_NEAR(b.dt_s, cStepTravel * r_min / v, 1e-11 * b.dt_s);  // stored at 12 digits
    EXPECT_TRUE(has_note(b, "step rule"));
    const double t_r = sim::rayleigh_time(r_min, p.particle_density_kg_m3, b.youngs_modulus_pa, b.material.poisson_ratio);
    EXPECT_NEAR(t_r, b.dt_s / 0.25, 1e-9 * t_r);
    // Two smallest particles: R* = r/2, m* = m/2, Y* = Y / (2 (1 - nu^2)).
    const double m = p.particle_density_kg_m3 * 4.0 / 3.0 * cPi * r_min * r_min * r_min;
    const double nu = b.material.poisson_ratio;
    overlap_over_r.push_back(sim::hertz_max_overlap(0.5 * m, 0.5 * r_min, b.youngs_modulus_pa / (2.0 * (1.0 - nu * nu)), v) / r_min);
  }
  ASSERT_EQ(overlap_over_r.size(), 2u);
  EXPECT_NEAR(overlap_over_r[1], overlap_over_r[0], 1e-9 * overlap_over_r[0]);
  // An explicit --dt-s (o.dt_s > 0) replaces the rule.
  TwinOptions o = with_target(150);
  o.dt_s = 1e-6;
  EXPECT_DOUBLE_EQ(plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o).dt_s, 1e-6);
}

TEST(TwinScalingRule, ContainerNarrowerThanTwentyRadiiIsRefused) {
  db::Container narrow = lab_container();
  narrow.inner_diameter_m = 2.5e-3;  // 16.7 radii of 300 um
  expect_refusal([&] { (void)plan_twin_bed(lab_powder(), narrow, 5e-3, cPhi, with_target(150)); },
                 Subject::container, "narrower than 20 mean particle radii");
  narrow.inner_diameter_m = 3.0e-3 * (1.0 + 1e-9);  // just wide enough: planned at s ~ 1
  const TwinBed b = plan_twin_bed(lab_powder(), narrow, 5e-3, cPhi, with_target(150));
  EXPECT_NEAR(b.scale, 1.0, 1e-8);
}

TEST(TwinScalingRule, BedNeedingMoreThanMaxParticlesIsRefused) {
  TwinOptions o = with_target(150);
  o.max_particles = 200;  // the lab's bed needs 275 at the wall limit
  expect_refusal([&] { (void)plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o); }, Subject::bed_size,
                 "needs 275 particles");
  o.max_particles = 275;
  EXPECT_EQ(plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o).particle_count, 275);
}

TEST(TwinScalingRule, MeasuredPsdWithoutTableIsRefused) {
  db::Powder p = lab_powder();
  p.psd_kind = db::PsdKind::measured;
  expect_refusal([&] { (void)plan_twin_bed(p, lab_container(), cLabFill_m, cPhi, with_target(150)); }, Subject::powder,
                 "has no particle size distribution");
  expect_refusal([&] { (void)powder_distribution(p); }, Subject::powder, "'steel300'");
}

TEST(TwinScalingRule, UnknownMaterialIsRefused) {
  db::Powder p = lab_powder();
  p.material_key = "unobtainium";
  expect_refusal([&] { (void)plan_twin_bed(p, lab_container(), cLabFill_m, cPhi, with_target(150)); }, Subject::powder,
                 "material 'unobtainium', which the catalogue does not know");
  TwinOptions o = with_target(150);
  o.base = sim::SceneSpec{};  // a base scene without [[materials]]
  expect_refusal([&] { (void)plan_twin_bed(lab_powder(), lab_container(), cLabFill_m, cPhi, o); },
                 Subject::base_scene, "no [[materials]]");
}

}  // namespace
}  // namespace rigtwin::twin
