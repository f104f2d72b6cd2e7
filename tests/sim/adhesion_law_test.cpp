// Adhesion laws. JKR (Johnson, Kendall & Roberts 1971): pull-off force 1.5 pi w R*, contact
// breaking at xi_c = -(3/4)(pi^2 w^2 R*/Y*^2)^{1/3}, hysteresis (no force on approach before
// touching), zero-load overlap from a0 = (9 pi w R*^2/(2 Y*))^{1/3}. Van der Waals, Eq. 14:
// F = A_H R*/(6 s^2), s >= D_min, zero beyond the 1 um cut-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "engine_test_util.hpp"
#include "rigtwin/sim/contact/adhesion_jkr.hpp"
#include "rigtwin/sim/contact/adhesion_vdw.hpp"
#include "rigtwin/sim/contact/composed.hpp"
#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"

namespace rigtwin::sim {
namespace {

using namespace contact;
using Jkr = ComposedLaw<HertzMindlinRestitution, NoTangential, NoRolling, JkrAdhesion>;
using Vdw = ComposedLaw<HertzMindlinRestitution, NoTangential, NoRolling, VdwAdhesion>;

constexpr double cW = 0.2;      // J/m^2 work of adhesion
constexpr double cYs = 2.747e7; // Y*
constexpr double cRs = 15e-6;   // R*

PairMaterial material() {
  PairMaterial m;
  m.y_star_pa = cYs;
  m.g_star_pa = 5.6e6;
  m.restitution = 1.0;
  m.work_of_adhesion_j_m2 = cW;
  return m;
}

PairGeometry at_overlap(double inXi) {
  PairGeometry g;
  g.overlap_m = inXi;
  g.n = {1, 0, 0};
  g.r_eff_m = cRs;
  g.m_eff_kg = 1e-10;
  g.dt_s = 1e-9;
  return g;
}

// Normal force (positive repulsive) on the pair.
template <class R>
double normal_force(const R& r) { return -r.force_i.x; }

TEST(JkrAdhesion, PullOffForceAndBreakingOverlap) {
  const auto p = Jkr::make_params(material());
  const double fc = 1.5 * std::numbers::pi * cW * cRs;
  const double xic = jkr_break_overlap(cRs, cYs, cW);
  EXPECT_NEAR(xic, -0.75 * std::cbrt(std::numbers::pi * std::numbers::pi * cW * cW * cRs / (cYs * cYs)), 1e-20);
  Jkr::State s{};
  // Load, then unload under displacement control down to xi_c: the largest attraction is F_c.
  double fmin = 0.0;
  const double xi0 = 50.0 * std::abs(xic);
  int steps = 200000;
  for (int k = 0; k <= steps; ++k) {
    const double xi = xi0 - (xi0 - 1.001 * xic) * k / steps;
    const auto r = Jkr::evaluate(p, at_overlap(xi), s);
    if (xi > xic) {
      ASSERT_TRUE(r.active) << "JKR contact must survive to xi_c; broke at " << xi;
      fmin = std::min(fmin, normal_force(r));
    }
  }
  EXPECT_NEAR(-fmin / fc, 1.0, 0.01);
  // Past xi_c the contact has broken...
  EXPECT_FALSE(Jkr::evaluate(p, at_overlap(0.5 * xic), s).active) << "hysteresis: no force when approaching";
  // ...and forms again only at touching.
  EXPECT_TRUE(Jkr::evaluate(p, at_overlap(1e-12), s).active);
  EXPECT_TRUE(Jkr::evaluate(p, at_overlap(0.5 * xic), s).active);
}

// The contact radius solves the JKR relation xi = a^2/R* - sqrt(2 pi w a / Y*) (Johnson, Kendall &
// Roberts 1971; Maugis, Contact, Adhesion and Rupture of Elastic Solids, 2000, Eq. 5.109) on the
// stable branch, over eight decades of R*, Y*, w and from xi_c to 1e4 |xi_c|: residual below
// 1e-13 of the overlap scale a^2/R*, a beyond the turning point a_c = (pi w R*^2 / (8 Y*))^{1/3}.
TEST(JkrAdhesion, ContactRadiusSolvesTheJkrRelation) {
  int checked = 0;
  for (const double r : {1e-7, 1e-5, 1e-3}) {
    for (const double y : {1e4, 1e7, 1e11}) {
      for (const double w : {1e-6, 1e-2, 1.0}) {
        const double xic = jkr_break_overlap(r, y, w);
        const double ac = std::cbrt(std::numbers::pi * w * r * r / (8.0 * y));
        for (const double q : {0.999, 0.9, 0.5, 0.0, -0.5, -3.0, -30.0, -1e3, -1e4}) {
          const double xi = q * xic;  // q > 0: negative overlap (a bonded pair pulled apart)
          const double a = jkr_contact_radius(xi, r, y, w);
          const double residual = a * a / r - std::sqrt(2.0 * std::numbers::pi * w * a / y) - xi;
          EXPECT_LE(std::abs(residual), 1e-13 * std::max(a * a / r, std::abs(xi))) << "R* " << r << " Y* " << y << " w " << w << " xi " << xi;
          EXPECT_GE(a, ac * (1.0 - 1e-9)) << "the stable branch";
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 243);
  // w = 0 is Hertz: a = sqrt(R* xi).
  EXPECT_NEAR(jkr_contact_radius(1e-8, 1e-5, 1e9, 0.0), std::sqrt(1e-13), 1e-15 * std::sqrt(1e-13));
}

// The warm start (the contact's sqrt(a) of the last step, JkrAdhesion::State) reaches the cold
// start's root from either side and from far off: g(u) is convex beyond the turning point, so
// the first Newton step lands right of the root; a start at or left of the turning point falls
// back to the cold start. Same 243 cases as above, five starts each, agreement to 1e-14.
TEST(JkrAdhesion, WarmStartReachesTheColdStartsRoot) {
  int checked = 0;
  for (const double r : {1e-7, 1e-5, 1e-3}) {
    for (const double y : {1e4, 1e7, 1e11}) {
      for (const double w : {1e-6, 1e-2, 1.0}) {
        const double xic = jkr_break_overlap(r, y, w);
        const double uc = std::sqrt(std::cbrt(std::numbers::pi * w * r * r / (8.0 * y)));
        for (const double q : {0.999, 0.9, 0.5, 0.0, -0.5, -3.0, -30.0, -1e3, -1e4}) {
          const double xi = q * xic;
          const double cold = jkr_contact_sqrt_radius(xi, r, y, w);
          for (const double start : {0.5 * uc, 0.999 * cold, 1.0001 * cold, 1.5 * cold, 3.0 * cold}) {
            const double warm = jkr_contact_sqrt_radius(xi, r, y, w, start);
            EXPECT_NEAR(warm, cold, 1e-14 * cold) << "R* " << r << " Y* " << y << " w " << w << " xi " << xi << " start " << start;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 1215);
}

TEST(JkrAdhesion, ZeroLoadOverlapInEngine) {
  // Two spheres released touching: they pull in and settle where F_JKR = 0, a = a0.
  MaterialProps m = test::peer_material(0.3, 0.0, 0.0);
  m.surface_energy_j_m2 = 0.5 * cW;
  const double r = 2.0 * cRs;
  EngineConfig cfg = test::bare_config(m, 2e-9);
  cfg.model.adhesion = AdhesionModel::jkr;
  ParticleStore st;
  st.add(test::sphere(1, {-r, 0, 0}, {}, r));
  st.add(test::sphere(2, {r - 1e-12, 0, 0}, {}, r));
  Simulation sim(cfg, std::move(st));
  sim.step(100000);
  const auto x = sim.particles().positions();
  const double xi = 2.0 * r - norm(x[1] - x[0]);
  const double ys = test::y_star();
  const double a0 = std::cbrt(9.0 * std::numbers::pi * cW * cRs * cRs / (2.0 * ys));
  const double xi0 = a0 * a0 / cRs - std::sqrt(2.0 * std::numbers::pi * cW * a0 / ys);
  EXPECT_NEAR(xi / xi0, 1.0, 0.01);
}

TEST(VdwAdhesion, HamakerForceLawAndCutoff) {
  const auto p = Vdw::make_params(material());
  const double dmin = 0.165e-9;
  const double ah = 24.0 * std::numbers::pi * dmin * dmin * 0.5 * cW;
  Vdw::State s{};
  for (double gap : {1e-9, 1e-8, 1e-7, 0.99e-6}) {
    const auto r = Vdw::evaluate(p, at_overlap(-gap), s);
    ASSERT_TRUE(r.active);
    EXPECT_NEAR(r.force_i.x / (ah * cRs / (6.0 * gap * gap)), 1.0, 1e-12) << "gap " << gap;  // attractive: +x on i
  }
  EXPECT_FALSE(Vdw::evaluate(p, at_overlap(-1.01e-6), s).active);
  // In contact: s = D_min, the DMT value 2 pi w R* on top of the Hertz force.
  const double xi = 1e-9;
  const auto r = Vdw::evaluate(p, at_overlap(xi), s);
  const double hertz = 4.0 / 3.0 * cYs * std::sqrt(cRs * xi) * xi;
  EXPECT_NEAR((hertz - normal_force(r)) / (2.0 * std::numbers::pi * cW * cRs), 1.0, 1e-9);
}

// The "adhesion" entry of the run's physics terms; a failure where the run has none.
PhysicsTerm adhesion_term(const Simulation& inSim) {
  for (const auto& t : inSim.physics_terms()) {
    if (t.name == "adhesion") return t;
  }
  ADD_FAILURE() << "physics_terms() has no adhesion entry";
  return {};
}

TEST(AutoAdhesion, SkipsWhenBondNumberIsSmallAndSaysSo) {
  MaterialProps m = test::peer_material();
  m.surface_energy_j_m2 = 1e-6;  // 300 um spheres: Bo ~ 1e-3
  EngineConfig cfg = test::bare_config(m, 1e-6);
  cfg.gravity_m_s2 = {0, 0, -9.81};
  cfg.model.adhesion = AdhesionModel::automatic;
  ParticleStore s;
  s.add(test::sphere(1, {0, 0, 0}, {}));
  Simulation sim(cfg, std::move(s));
  const PhysicsTerm skipped = adhesion_term(sim);
  EXPECT_FALSE(skipped.active);
  EXPECT_NE(skipped.reason.find("Bond number"), std::string::npos) << skipped.reason;
  // 30 um spheres with a real powder surface energy: adhesion matters (Bo >> 1).
  m.surface_energy_j_m2 = 0.1;
  cfg.materials = {m};
  ParticleStore s2;
  s2.add(test::sphere(1, {0, 0, 0}, {}, 15e-6));
  Simulation sim2(cfg, std::move(s2));
  const PhysicsTerm active = adhesion_term(sim2);
  EXPECT_TRUE(active.active) << active.reason;
}

// A scene pays only for the physics it uses: adhesion requested by name, but w = 0 for every
// pair and wall, adds no force (every law here scales with w), so it is compiled out and the bed
// follows the no-adhesion trajectory bit for bit (before, JKR ran its contact-radius Newton solve
// on every contact for nothing: 0.54x the baseline, docs/performance.md).
TEST(AutoAdhesion, RequestedAdhesionWithZeroSurfaceEnergyIsCompiledOutAndSaysSo) {
  MaterialProps m = test::peer_material();
  m.surface_energy_j_m2 = 0.0;
  EngineConfig base = test::bare_config(m, 2e-6);
  base.model.tangential = TangentialModel::mindlin_history;
  base.model.rolling = RollingModel::cdt;
  base.gravity_m_s2 = {0, 0, -9.81};
  add_cylinder_container(base, 2e-3, 0.0, std::nullopt);  // walls of bare_config's material, w = 0
  const ParticleStore bed = test::random_bed(300, 2e-3, 1.5e-3, 5);
  Simulation plain(base, bed);
  plain.step(6000);  // 12 ms: the bed has landed
  ASSERT_GT(plain.contact_count(), 50u);
  for (const AdhesionModel requested : {AdhesionModel::jkr, AdhesionModel::vdw, AdhesionModel::jkr_vdw}) {
    EngineConfig cfg = base;
    cfg.model.adhesion = requested;
    Simulation sim(cfg, bed);
    const PhysicsTerm t = adhesion_term(sim);
    EXPECT_FALSE(t.active) << to_string(requested);
    EXPECT_EQ(t.model, "none");
    EXPECT_NE(t.reason.find("w = 0 J/m^2 for every pair"), std::string::npos) << t.reason;
    EXPECT_NE(t.reason.find(std::string(to_string(requested))), std::string::npos) << t.reason;
    sim.step(6000);
    ASSERT_EQ(sim.particles().size(), plain.particles().size());
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      ASSERT_EQ(std::memcmp(&sim.particles().positions()[i], &plain.particles().positions()[i], sizeof(Vec3)), 0)
          << to_string(requested) << ", particle " << i;
    }
  }
  // One pair with w > 0 keeps the requested law: here particle on particle, while the walls stay
  // at w = 0 (under either mixing rule a wall pair with one w = 0 may mix to zero; the pair of
  // particles cannot).
  EngineConfig pairs_only = base;
  pairs_only.model.adhesion = AdhesionModel::jkr;
  pairs_only.materials.front().surface_energy_j_m2 = 0.01;
  Simulation sticky(pairs_only, bed);
  const PhysicsTerm kept = adhesion_term(sticky);
  EXPECT_TRUE(kept.active) << kept.reason;
  EXPECT_EQ(kept.model, "jkr");
}

}  // namespace
}  // namespace rigtwin::sim
