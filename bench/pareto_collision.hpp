#pragma once
// One head-on binary collision of two 300 um 316L spheres (Hertz-Mindlin restitution damping,
// e = 0.5, no friction, no gravity) run by the engine at a given time step, and the same
// collision integrated independently (reference-physics.md: "integrate m* xi'' = -F_n(xi, xi')
// for one collision"; the method of tests/sim/viscoelastic_restitution_test.cpp): RK4 at 20 000
// steps per contact time, in SI, of the law of contact/hertz_mindlin_restitution.hpp
//   F_n = (4/3) Y* sqrt(R* xi) xi + 2 sqrt(5/6) |beta| sqrt(2 Y* sqrt(R* xi) m*) xi',
//   beta = ln e / sqrt(ln^2 e + pi^2), unclamped (the default, as the peers),
// so the difference is the engine's time-integration error alone. The law's own e differs from
// the nominal e by a little (peers/README: 0.507 at dt = 2e-6 s), which is reported apart.
// Contact start and end are located by linear interpolation of the overlap between steps, so the
// contact time is not quantised to whole steps.
#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>

#include "rigtwin/sim/simulation.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::bench {

struct CollisionResult {
  double restitution = 0.0;
  double contact_time_s = 0.0;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

struct Sphere316 {
  double radius_m = 150e-6;
  double density_kg_m3 = 7980.0;
  double poisson = 0.3;
  double restitution = 0.5;
  [[nodiscard]] double mass_kg() const { return 4.0 / 3.0 * std::numbers::pi * std::pow(radius_m, 3) * density_kg_m3; }
};

/// The independent reference (RK4, SI) for two equal spheres of modulus inY_pa at speed inV_m_s.
inline CollisionResult reference_collision(const Sphere316& inS, double inY_pa, double inV_m_s) {
  using std::sqrt;
  const double ystar = sim::effective_youngs_modulus(inY_pa, inS.poisson, inY_pa, inS.poisson);
  const double mstar = 0.5 * inS.mass_kg(), rstar = 0.5 * inS.radius_m;
  const double l = std::log(inS.restitution);
  const double beta = std::abs(l / sqrt(l * l + std::numbers::pi * std::numbers::pi));
  // State (overlap xi, rate xi') and its time derivative.
  struct Xv {
    double x, v;
    Xv operator+(const Xv& o) const { return {x + o.x, v + o.v}; }
    Xv operator*(double k) const { return {k * x, k * v}; }
  };
  auto deriv = [&](const Xv& s) -> Xv {
    if (s.x <= 0.0) return {s.v, 0.0};
    const double a = sqrt(rstar * s.x);
    const double f = 4.0 / 3.0 * ystar * a * s.x + 2.0 * sqrt(5.0 / 6.0) * beta * sqrt(2.0 * ystar * a * mstar) * s.v;
    return {s.v, -f / mstar};
  };
  const double h = sim::hertz_contact_time(mstar, rstar, ystar, inV_m_s) / 20000.0;
  Xv s{0.0, inV_m_s};
  for (std::int64_t k = 1; k < 10'000'000; ++k) {
    const Xv d1 = deriv(s), d2 = deriv(s + d1 * (0.5 * h)), d3 = deriv(s + d2 * (0.5 * h)), d4 = deriv(s + d3 * h);
    const Xv n = s + (d1 + d2 * 2.0 + d3 * 2.0 + d4) * (h / 6.0);
    if (n.x <= 0.0 && k > 1) {
      const double u = s.x / (s.x - n.x);  // the separation within this step, linearly
      return {-(s.v + u * (n.v - s.v)) / inV_m_s, (static_cast<double>(k - 1) + u) * h, k, 0.0, 0.0};
    }
    s = n;
  }
  return {};
}

/// The engine's run of the same collision at time step inDt_s.
inline CollisionResult engine_collision(const Sphere316& inS, double inY_pa, double inV_m_s, double inDt_s) {
  sim::MaterialProps m;
  m.name = "316L";
  m.youngs_modulus_pa = inY_pa;
  m.poisson_ratio = inS.poisson;
  m.density_kg_m3 = inS.density_kg_m3;
  m.restitution = inS.restitution;
  sim::EngineConfig c;
  c.materials = {m};
  c.wall_materials = {m};
  c.gravity_m_s2 = {};
  c.dt.fixed_s = inDt_s;
  c.model.tangential = sim::TangentialModel::none;
  c.model.rolling = sim::RollingModel::none;
  const double r = inS.radius_m, gap = 0.01 * r;
  sim::ParticleStore s;
  for (const double side : {-1.0, 1.0}) {
    sim::ParticleInit p;
    p.radius_m = r;
    p.density_kg_m3 = inS.density_kg_m3;
    p.position_m = {side * (r + 0.5 * gap), 0.0, 0.0};
    p.velocity_m_s = {-side * 0.5 * inV_m_s, 0.0, 0.0};
    s.add(p);
  }
  const std::clock_t c0 = std::clock();
  const auto w0 = std::chrono::steady_clock::now();
  sim::Simulation run(c, std::move(s));
  CollisionResult out;
  auto overlap = [&] {
    const auto x = run.particles().positions();
    return 2.0 * r - sim::norm(x[1] - x[0]);
  };
  double before = overlap(), t_start = -1.0;
  for (int k = 0; k < 10'000'000; ++k) {
    run.step(1);
    const double now = overlap();
    const double t = run.time_s();
    if (t_start < 0.0 && now > 0.0) t_start = t - inDt_s * now / (now - before);
    if (t_start >= 0.0 && now <= 0.0) {
      out.contact_time_s = t - inDt_s * now / (now - before) - t_start;
      break;
    }
    before = now;
  }
  const auto v = run.particles().velocities();
  out.restitution = (v[1].x - v[0].x) / inV_m_s;
  out.steps = run.step_count();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  out.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return out;
}

}  // namespace rigtwin::bench
