// The batched pair loop (sim/src/pair_batch.hpp: contacts collected branch-free, evaluated lane-
// parallel, scattered in the canonical order) against a direct O(N^2) evaluation of the same
// contact law, pair by pair, with the geometry written out here from the conventions of
// contact/geometry.hpp. Forces and torques on every sphere must agree to rounding. A lane or
// batch mix-up (a wrong partner, a wrong parameter set, a result scattered to the wrong sphere,
// a history reset in the wrong place) gives errors of the order of the force itself. Two
// particle types with different moduli exercise the per-lane parameter gather; one type the
// uniform path. Spheres of unequal radii on a jittered, slightly compressed lattice give a mix of
// touching list entries and entries in the skin, with random velocities and spins so that every
// term (Hertz damping, Mindlin spring and damping, Coulomb sliding, CDT and EPSD rolling) acts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine_test_util.hpp"
#include "pair_table.hpp"  // private (rigtwin::sim_internal)
#include "rigtwin/sim/contact/composed.hpp"
#include "rigtwin/sim/contact/hertz_brilliantov.hpp"
#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"
#include "rigtwin/sim/contact/linear_spring_dashpot.hpp"
#include "rigtwin/sim/contact/mindlin_tangential.hpp"
#include "rigtwin/sim/contact/no_term.hpp"
#include "rigtwin/sim/contact/rolling_cdt.hpp"
#include "rigtwin/sim/contact/rolling_epsd.hpp"

namespace rigtwin::sim {
namespace {

namespace c = contact;
constexpr double cDt = 1e-7;

// 6 x 6 x 6 spheres, radii R (1 +- 4 %), spacing 2 R, jittered by +-0.03 R: about half the
// nearest-neighbour entries overlap (by up to 0.14 R, under the engine's 0.2 limit), the rest
// lie in the skin. Spins up to 2000 rad/s make some contacts slide (Coulomb limit).
ParticleStore lattice(std::uint32_t inTypes, std::uint32_t inSeed) {
  std::mt19937_64 rng(inSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ParticleStore s;
  std::int64_t id = 1;
  for (int ix = 0; ix < 6; ++ix)
    for (int iy = 0; iy < 6; ++iy)
      for (int iz = 0; iz < 6; ++iz) {
        const double sp = 2.0 * test::cR;
        ParticleInit p = test::sphere(id++, {ix * sp + 0.03 * test::cR * u(rng), iy * sp + 0.03 * test::cR * u(rng),
                                             iz * sp + 0.03 * test::cR * u(rng)},
                                      {0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)}, test::cR * (1.0 + 0.04 * u(rng)));
        p.angular_velocity_rad_s = {2000.0 * u(rng), 2000.0 * u(rng), 2000.0 * u(rng)};
        p.type = static_cast<std::uint32_t>(rng() % inTypes);
        s.add(p);
      }
  return s;
}

EngineConfig config(std::uint32_t inTypes, NormalModel inNormal, RollingModel inRolling) {
  MaterialProps a = test::peer_material();
  a.rolling_damping = 0.3;
  MaterialProps b = a;
  b.name = "stiffer";
  b.youngs_modulus_pa = 4.0 * a.youngs_modulus_pa;
  b.friction = 0.1;  // sliding is reached at lower tangential force
  EngineConfig cfg = test::bare_config(a, cDt);
  if (inTypes == 2) cfg.materials = {a, b};
  cfg.model.normal = inNormal;
  cfg.model.tangential = TangentialModel::mindlin_history;
  cfg.model.rolling = inRolling;
  cfg.model.linear_stiffness_n_m = 2e3;
  return cfg;
}

/// The direct evaluation: every pair i < j in index order, F_i += F, F_j -= F (Eq. 9-10).
template <class Law>
std::size_t direct_forces(const Simulation& inSim, const EngineConfig& inCfg, std::vector<Vec3>& outF, std::vector<Vec3>& outT) {
  const ParticleStore& p = inSim.particles();
  const std::size_t n = p.size();
  const std::size_t types = inCfg.materials.size();
  // Reference pair of each type for A_n (hertz_brilliantov), as the engine picks it.
  std::vector<double> rsum(types, 0.0), msum(types, 0.0), cnt(types, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    rsum[p.types()[i]] += p.radii()[i];
    msum[p.types()[i]] += p.masses()[i];
    cnt[p.types()[i]] += 1.0;
  }
  std::vector<c::PairMaterial> mat;
  for (std::size_t a = 0; a < types; ++a)
    for (std::size_t b = 0; b < types; ++b) {
      const double ra = rsum[a] / cnt[a], rb = rsum[b] / cnt[b], ma = msum[a] / cnt[a], mb = msum[b] / cnt[b];
      mat.push_back(detail::make_pair_material(inCfg.materials[a], inCfg.materials[b], inCfg.mixing, inCfg.model,
                                               ma * mb / (ma + mb), ra * rb / (ra + rb)));
    }
  std::size_t sliding = 0;  // contacts on the Coulomb limit: |F_t| = mu |F_n|
  outF.assign(n, Vec3{});
  outT.assign(n, Vec3{});
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 d = p.positions()[j] - p.positions()[i];
      const double r = std::sqrt(norm2(d));
      const double ri = p.radii()[i], rj = p.radii()[j];
      if (!(ri + rj - r > 0.0)) continue;
      c::PairGeometry g;
      g.n = (1.0 / r) * d;
      g.overlap_m = ri + rj - r;
      const Vec3 vr = p.velocities()[i] - p.velocities()[j] +
                      cross(ri * p.angular_velocities()[i] + rj * p.angular_velocities()[j], g.n);
      g.overlap_rate_m_s = dot(vr, g.n);
      g.vt_m_s = vr - g.overlap_rate_m_s * g.n;
      g.w_rel_rad_s = p.angular_velocities()[i] - p.angular_velocities()[j];
      g.r_eff_m = ri * rj / (ri + rj);
      g.m_eff_kg = p.masses()[i] * p.masses()[j] / (p.masses()[i] + p.masses()[j]);
      g.inv_inertia_i = p.inverse_inertias()[i];
      g.inv_inertia_j = p.inverse_inertias()[j];
      g.mass_i = p.masses()[i];
      g.mass_j = p.masses()[j];
      g.radius_i = ri;
      g.radius_j = rj;
      g.dt_s = cDt;
      typename Law::State s{};  // the engine's first evaluation starts every contact fresh
      const c::PairMaterial& m = mat[p.types()[i] * types + p.types()[j]];
      const auto res = Law::evaluate(Law::make_params(m), g, s);
      if (!res.active) continue;
      const double fn = dot(res.force_i, g.n);
      const Vec3 ft = res.force_i - fn * g.n;
      if (std::abs(norm(ft) - m.friction * std::abs(fn)) < 1e-9 * std::abs(fn)) ++sliding;
      outF[i] += res.force_i;
      outF[j] -= res.force_i;
      outT[i] += res.torque_i;
      outT[j] += res.torque_j;
    }
  }
  return sliding;
}

template <class Law>
void expect_batched_matches_direct(std::uint32_t inTypes, NormalModel inNormal, RollingModel inRolling) {
  SCOPED_TRACE(::testing::Message() << inTypes << " type(s), normal " << static_cast<int>(inNormal) << ", rolling "
                                    << static_cast<int>(inRolling));
  const EngineConfig cfg = config(inTypes, inNormal, inRolling);
  const Simulation sim(cfg, lattice(inTypes, 11));  // the constructor evaluates the forces once
  ASSERT_GT(sim.contact_count(), 150u) << "the lattice must be in contact";
  std::vector<Vec3> f, t;
  EXPECT_GT(direct_forces<Law>(sim, cfg, f, t), 0u) << "some contacts must slide (the Coulomb select of the laws)";
  double fmax = 0.0, tmax = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    fmax = std::max(fmax, norm(f[i]));
    tmax = std::max(tmax, norm(t[i]));
  }
  ASSERT_GT(fmax, 0.0);
  ASSERT_GT(tmax, 0.0);
  // Rounding only: the engine's geometry takes 1/sqrt(r^2) where this one divides by r, and the
  // order of the m* and R* operations differs; 1e-9 of the largest force is far above that and
  // far below any misplaced contact (which moves a whole contact force, > 1e-3 of the largest).
  const auto ef = sim.particles().forces();
  const auto et = sim.particles().torques();
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_LT(norm(ef[i] - f[i]), 1e-9 * fmax) << "force on sphere " << i;
    ASSERT_LT(norm(et[i] - t[i]), 1e-9 * tmax) << "torque on sphere " << i;
  }
}

using HmCdt = c::ComposedLaw<c::HertzMindlinRestitution, c::MindlinTangential, c::RollingCdt, c::NoAdhesion>;
using HmEpsd = c::ComposedLaw<c::HertzMindlinRestitution, c::MindlinTangential, c::RollingEpsd, c::NoAdhesion>;
using BrCdt = c::ComposedLaw<c::HertzBrilliantov, c::MindlinTangential, c::RollingCdt, c::NoAdhesion>;
using LinCdt = c::ComposedLaw<c::LinearSpringDashpot, c::MindlinTangential, c::RollingCdt, c::NoAdhesion>;

TEST(PairBatch, OneTypeMatchesTheDirectPairByPairEvaluation) {
  expect_batched_matches_direct<HmCdt>(1, NormalModel::hertz_mindlin_restitution, RollingModel::cdt);
  expect_batched_matches_direct<HmEpsd>(1, NormalModel::hertz_mindlin_restitution, RollingModel::epsd);
  expect_batched_matches_direct<BrCdt>(1, NormalModel::hertz_brilliantov, RollingModel::cdt);
  expect_batched_matches_direct<LinCdt>(1, NormalModel::linear_spring_dashpot, RollingModel::cdt);
}

TEST(PairBatch, TwoTypesMatchTheDirectPairByPairEvaluation) {
  expect_batched_matches_direct<HmCdt>(2, NormalModel::hertz_mindlin_restitution, RollingModel::cdt);
  expect_batched_matches_direct<HmEpsd>(2, NormalModel::hertz_mindlin_restitution, RollingModel::epsd);
}

}  // namespace
}  // namespace rigtwin::sim
