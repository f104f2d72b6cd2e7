// Viscoelastic Hertz (Eq. 11-12, Brilliantov et al. 1996): the engine's restitution against an
// independent high-accuracy integration of the same force law written here (RK4, tiny steps,
// SI units), and its speed dependence (Ramirez et al., PRE 60, 4465, 1999: e falls with v).
#include <gtest/gtest.h>

#include <cmath>

#include "engine_test_util.hpp"
#include "rigtwin/sim/restitution.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {
namespace {

using test::cR;

// Independent reference: m* xi'' = -max(0, E xi^1.5 + 1.5 A E sqrt(xi) xi'), E = 4/3 Y* sqrt(R*),
// integrated in SI with RK4 at 200 000 steps per contact time; e = -xi'(end) / v.
double reference_restitution(double inAn, double inMeff, double inReff, double inYstar, double inV) {
  const double e_mod = 4.0 / 3.0 * inYstar * std::sqrt(inReff);
  auto acc = [&](double x, double v) {
    if (x <= 0.0) return 0.0;
    const double f = e_mod * x * std::sqrt(x) + 1.5 * inAn * e_mod * std::sqrt(x) * v;
    return f > 0.0 ? -f / inMeff : 0.0;
  };
  const double h = hertz_contact_time(inMeff, inReff, inYstar, inV) / 200000.0;
  double x = 0.0, v = inV;
  for (int k = 0; k < 10'000'000; ++k) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn <= 0.0 || (vn < 0.0 && acc(xn, vn) == 0.0)) return -vn / inV;
    x = xn;
    v = vn;
  }
  return 0.0;
}

double engine_restitution(double inE, double inVref, double inV) {
  EngineConfig cfg = test::bare_config(test::peer_material(inE), 1.0);
  cfg.model.normal = NormalModel::hertz_brilliantov;
  cfg.model.reference_speed_m_s = inVref;
  const double mstar = 0.5 * test::sphere_mass(), rstar = 0.5 * cR;
  cfg.dt.fixed_s = hertz_contact_time(mstar, rstar, test::y_star(), inV) / 4000.0;
  ParticleStore s;
  s.add(test::sphere(1, {-1.01 * cR, 0, 0}, {0.5 * inV, 0, 0}));
  s.add(test::sphere(2, {1.01 * cR, 0, 0}, {-0.5 * inV, 0, 0}));
  Simulation sim(cfg, std::move(s));
  bool touched = false;
  for (int k = 0; k < 1'000'000; ++k) {
    sim.step(1);
    const auto x = sim.particles().positions();
    const double overlap = 2.0 * cR - norm(x[1] - x[0]);
    if (overlap > 0.0) touched = true;
    if (touched && overlap <= 0.0) break;
  }
  const auto v = sim.particles().velocities();
  return (v[1].x - v[0].x) / inV;
}

TEST(ViscoelasticHertz, AnFromRestitutionReproducesEAtReferenceSpeed) {
  const double mstar = 0.5 * test::sphere_mass(), rstar = 0.5 * cR;
  for (double e : {0.3, 0.5, 0.8}) {
    const double an = brilliantov_an_from_restitution(e, mstar, rstar, test::y_star(), 0.5);
    EXPECT_GT(an, 0.0);
    EXPECT_NEAR(reference_restitution(an, mstar, rstar, test::y_star(), 0.5), e, 0.005 * e) << "e = " << e;
  }
}

TEST(ViscoelasticHertz, EngineRestitutionMatchesIndependentIntegration) {
  const double mstar = 0.5 * test::sphere_mass(), rstar = 0.5 * cR;
  const double vref = 0.5;
  const double an = brilliantov_an_from_restitution(0.5, mstar, rstar, test::y_star(), vref);
  double previous = 1.0;
  for (double v : {0.05, 0.5, 2.0}) {
    const double ref = reference_restitution(an, mstar, rstar, test::y_star(), v);
    const double got = engine_restitution(0.5, vref, v);
    EXPECT_NEAR(got, ref, 0.005 * ref) << "v = " << v;
    // Speed dependence: e falls with impact speed (Ramirez et al. 1999).
    EXPECT_LT(ref, previous) << "v = " << v;
    previous = ref;
  }
}

}  // namespace
}  // namespace rigtwin::sim
