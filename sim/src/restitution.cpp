// Viscoelastic Hertz restitution and its inverse (restitution.hpp).
#include <cmath>

#include "rigtwin/sim/restitution.hpp"

namespace rigtwin::sim {
namespace {

struct State {
  double x;
  double v;
};

// Dimensionless Eq. 11 acceleration, clamped so damping never attracts.
double accel(double inX, double inV, double inA) noexcept {
  if (inX <= 0.0) return 0.0;
  const double s = std::sqrt(inX);
  const double f = inX * s + 1.5 * inA * s * inV;
  return f > 0.0 ? -f : 0.0;
}

}  // namespace

double brilliantov_restitution_dimensionless(double inA) {
  constexpr double h = 2.5e-4;
  State s{0.0, 1.0};
  for (int k = 0; k < 4'000'000; ++k) {
    // RK4 on (x, v).
    const double k1x = s.v, k1v = accel(s.x, s.v, inA);
    const double k2x = s.v + 0.5 * h * k1v, k2v = accel(s.x + 0.5 * h * k1x, s.v + 0.5 * h * k1v, inA);
    const double k3x = s.v + 0.5 * h * k2v, k3v = accel(s.x + 0.5 * h * k2x, s.v + 0.5 * h * k2v, inA);
    const double k4x = s.v + h * k3v, k4v = accel(s.x + h * k3x, s.v + h * k3v, inA);
    const State n{s.x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), s.v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)};
    if (s.v < 0.0 && accel(n.x, n.v, inA) == 0.0 && n.x > 0.0) {
      return -n.v;  // the clamped force has let go: free flight from here on
    }
    if (n.x <= 0.0 && k > 0) {
      // Separation within this step: interpolate the velocity at x = 0.
      const double u = s.x / (s.x - n.x);
      return -(s.v + u * (n.v - s.v));
    }
    s = n;
  }
  return 0.0;
}

double brilliantov_restitution(double inAn_s, double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s) {
  const double e_mod = 4.0 / 3.0 * inYstar_pa * std::sqrt(inReff_m);
  const double xi0 = std::pow(inMeff_kg * inSpeed_m_s * inSpeed_m_s / e_mod, 0.4);
  const double t0 = xi0 / inSpeed_m_s;
  return brilliantov_restitution_dimensionless(inAn_s / t0);
}

double brilliantov_an_from_restitution(double inE, double inMeff_kg, double inReff_m, double inYstar_pa, double inSpeed_m_s) {
  if (inE >= 1.0) return 0.0;
  const double e_mod = 4.0 / 3.0 * inYstar_pa * std::sqrt(inReff_m);
  const double xi0 = std::pow(inMeff_kg * inSpeed_m_s * inSpeed_m_s / e_mod, 0.4);
  const double t0 = xi0 / inSpeed_m_s;
  double lo = 0.0, hi = 0.1;
  while (brilliantov_restitution_dimensionless(hi) > inE && hi < 1e3) hi *= 2.0;
  for (int k = 0; k < 48; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (brilliantov_restitution_dimensionless(mid) > inE) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi) * t0;
}

}  // namespace rigtwin::sim
