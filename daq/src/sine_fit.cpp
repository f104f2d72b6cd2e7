#include "rigtwin/daq/sine_fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rigtwin/daq/spectrum.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "sine_problem.hpp"

namespace rigtwin::daq {

using detail::LinearSolution;
using detail::SineProblem;

namespace {

constexpr double kTwoPi = 2.0 * model::kPi;
constexpr std::size_t kMinSamples = 8;
// Converged when the last omega step moves the phase at the record's ends by less than this.
constexpr double kPhaseTolerance_rad = 1e-9;

struct OmegaFit {
  double omega = 0.0;
  LinearSolution lin;
  bool converged = false;
  int iterations = 0;
  SineFitMethod method = SineFitMethod::gauss_newton;
};

/// IEEE 1057 four-parameter iteration: each step solves the linearised (a, b, c, d_omega)
/// problem, then re-solves (a, b, c) exactly at the new omega; a step that raises the cost is
/// halved (up to 20 times). Fails if the iteration leaves +-3 bins of the start (it has locked
/// onto something else) or stalls before the tolerance.
OmegaFit gauss_newton(SineProblem& p, double omega0, int max_iterations) {
  OmegaFit f;
  f.omega = omega0;
  f.lin = p.solve_linear(omega0);
  if (!f.lin.ok()) return f;
  const double half_span = 0.5 * p.span_s();
  const double max_excursion = 3.0 * kTwoPi / p.span_s();
  for (int it = 1; it <= max_iterations; ++it) {
    f.iterations = it;
    const double d = p.gauss_newton_delta(f.omega, f.lin);
    if (!std::isfinite(d)) return f;
    double lambda = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 20; ++halving, lambda *= 0.5) {
      const double trial = f.omega + lambda * d;
      if (!(trial > 0.0) || std::abs(trial - omega0) > max_excursion) continue;
      const LinearSolution lin = p.solve_linear(trial);
      // A tiny relative slack: at the minimum, rounding can make an exact step look uphill.
      if (lin.ok() && lin.ssr <= f.lin.ssr * (1.0 + 1e-12)) {
        f.omega = trial;
        f.lin = lin;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // At the floating-point limit of the minimum, no step helps: that is convergence.
      f.converged = std::abs(d) * half_span < 1e-6;
      return f;
    }
    if (std::abs(lambda * d) * half_span < kPhaseTolerance_rad) {
      f.converged = true;
      return f;
    }
  }
  return f;
}

/// Brent's minimisation (parabolic interpolation + golden section) of the concentrated cost
/// SSR(omega) on [lo, hi], started from a grid minimum x.
OmegaFit brent_search(SineProblem& p, double lo, double hi, double x0, int& evaluations) {
  const double golden = 0.3819660112501051;
  const double tol = kPhaseTolerance_rad / (0.5 * p.span_s());
  auto cost = [&](double w) {
    ++evaluations;
    return p.solve_linear(w).ssr;
  };
  double x = x0, w = x0, v = x0;
  double fx = cost(x), fw = fx, fv = fx;
  double d = 0.0, e = 0.0;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const double m = 0.5 * (lo + hi);
    const double tol1 = tol + 1e-12 * std::abs(x);
    if (std::abs(x - m) <= 2.0 * tol1 - 0.5 * (hi - lo)) {
      converged = true;
      break;
    }
    bool golden_step = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double pp = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) pp = -pp;
      q = std::abs(q);
      if (std::abs(pp) < std::abs(0.5 * q * e) && pp > q * (lo - x) && pp < q * (hi - x)) {
        e = d;
        d = pp / q;
        const double u = x + d;
        if (u - lo < 2.0 * tol1 || hi - u < 2.0 * tol1) d = x < m ? tol1 : -tol1;
        golden_step = false;
      }
    }
    if (golden_step) {
      e = (x < m ? hi : lo) - x;
      d = golden * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d > 0 ? tol1 : -tol1);
    const double fu = cost(u);
    if (fu <= fx) {
      (u < x ? hi : lo) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  OmegaFit f;
  f.omega = x;
  f.lin = p.solve_linear(x);
  f.converged = converged && f.lin.ok();
  f.method = SineFitMethod::concentrated_search;
  return f;
}

/// The robust fallback: the concentrated cost on a 61-point grid over +-1.5 bins around the
/// start (the main lobe is ~2 bins wide, so the global minimum lies in the grid cell of the grid
/// minimum), then Brent in that cell, then a Gauss-Newton polish for the covariance point.
OmegaFit concentrated_search(SineProblem& p, double omega0) {
  const double bin = kTwoPi / p.span_s();
  const double lo = std::max(omega0 - 1.5 * bin, 0.05 * bin);
  const double hi = omega0 + 1.5 * bin;
  constexpr int kGrid = 61;
  const double step = (hi - lo) / (kGrid - 1);
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  int best_i = 0;
  for (int i = 0; i < kGrid; ++i) {
    const double c = p.solve_linear(lo + step * i).ssr;
    ++evaluations;
    if (c < best) {
      best = c;
      best_i = i;
    }
  }
  const double x0 = lo + step * best_i;
  OmegaFit f = brent_search(p, std::max(lo, x0 - step), std::min(hi, x0 + step), x0, evaluations);
  f.iterations = evaluations;
  return f;
}

OmegaFit fit_omega(SineProblem& p, double omega0, const SineFitOptions& options) {
  OmegaFit f = gauss_newton(p, omega0, options.max_iterations);
  if (f.converged) return f;
  return concentrated_search(p, omega0);
}

void fill_common(SineProblem& p, const LinearSolution& lin, double omega, SineFitResult& r) {
  r.amplitude_m = std::hypot(lin.a, lin.b);
  r.frequency_hz = omega / kTwoPi;
  // a sin(w tau) + b cos(w tau) = A sin(w tau + phi'), tan phi' = b / a; tau = t - t_c.
  r.phase_rad = wrap_phase(std::atan2(lin.b, lin.a) - omega * p.centre_s());
  r.offset_m = lin.c;
  r.samples_used = p.used_count();
  r.samples_missing = p.missing_count();
  r.samples_rejected = p.rejected_count();
  r.residual_rms_m = std::sqrt(lin.ssr / static_cast<double>(p.used_count()));
  r.cycles = r.frequency_hz * p.used_span_s();
}

/// Propagates the covariance of (a, b, c, omega) to (A, phi_0, C, f) through the Jacobian G of
/// A = hypot(a, b), phi_0 = atan2(b, a) - omega t_c, f = omega / 2 pi.
void fill_uncertainty(const Eigen::Matrix4d& cov, const LinearSolution& lin, double t_c,
                      SineFitResult& r) {
  const double a2 = lin.a * lin.a + lin.b * lin.b;
  const double amp = std::sqrt(a2);
  Eigen::Matrix4d g = Eigen::Matrix4d::Zero();
  if (amp > 0.0) {
    g(0, 0) = lin.a / amp;
    g(0, 1) = lin.b / amp;
    g(1, 0) = -lin.b / a2;
    g(1, 1) = lin.a / a2;
  }
  g(1, 3) = -t_c;
  g(2, 2) = 1.0;
  g(3, 3) = 1.0 / kTwoPi;
  const Eigen::Matrix4d out = g * cov * g.transpose();
  auto sd = [](double v) { return v > 0.0 ? std::sqrt(v) : 0.0; };
  r.amplitude_u_m = sd(out(0, 0));
  r.phase_u_rad = sd(out(1, 1));
  r.offset_u_m = sd(out(2, 2));
  r.frequency_u_hz = sd(out(3, 3));
}

}  // namespace

std::string_view to_string(SineFitMethod method) noexcept {
  switch (method) {
    case SineFitMethod::three_parameter: return "three-parameter";
    case SineFitMethod::gauss_newton: return "four-parameter gauss-newton";
    case SineFitMethod::concentrated_search: return "four-parameter concentrated search";
  }
  return "unknown";
}

double wrap_phase(double phase_rad) noexcept {
  double p = std::remainder(phase_rad, kTwoPi);  // [-pi, pi]
  if (p <= -model::kPi) p += kTwoPi;
  return p;
}

SineFitResult fit_sine_4param(std::span<const double> t_s, std::span<const double> y,
                              const SineFitOptions& options) {
  SineProblem p(t_s, y, kMinSamples);
  SineFitResult r;
  double f0 = options.initial_frequency_hz;
  if (!(f0 > 0.0)) f0 = estimate_spectral_peak(p.times(), p.values()).frequency_hz;
  r.initial_frequency_hz = f0;

  OmegaFit f;
  double omega_start = kTwoPi * f0;
  const int passes = std::max(1, options.max_robust_passes);
  for (int pass = 1; pass <= passes; ++pass) {
    f = fit_omega(p, omega_start, options);
    r.robust_passes = pass;
    if (!f.lin.ok() || options.outlier_k_sigma <= 0.0) break;
    if (!p.reject_outliers(f.omega, f.lin, options.outlier_k_sigma)) break;
    omega_start = f.omega;
    if (pass == passes) f = fit_omega(p, omega_start, options);  // fit the final inlier set
  }
  if (!f.lin.ok()) {
    throw InputError("sine fit", "no sine resolvable: the least-squares problem is singular near " +
                                     std::to_string(f0) + " Hz");
  }
  fill_common(p, f.lin, f.omega, r);
  fill_uncertainty(p.covariance4(f.omega, f.lin), f.lin, p.centre_s(), r);
  r.converged = f.converged;
  r.iterations = f.iterations;
  r.method = f.method;
  r.low_confidence = !r.converged || r.cycles < options.min_cycles;
  return r;
}

SineFitResult fit_sine_3param(std::span<const double> t_s, std::span<const double> y,
                              double frequency_hz, const SineFitOptions& options) {
  if (!std::isfinite(frequency_hz) || frequency_hz <= 0.0) {
    throw InputError("frequency_hz", "must be finite and > 0, got " + std::to_string(frequency_hz));
  }
  SineProblem p(t_s, y, kMinSamples);
  const double omega = kTwoPi * frequency_hz;
  SineFitResult r;
  r.initial_frequency_hz = frequency_hz;
  LinearSolution lin = p.solve_linear(omega);
  const int passes = std::max(1, options.max_robust_passes);
  for (int pass = 1; pass <= passes && lin.ok(); ++pass) {
    r.robust_passes = pass;
    if (options.outlier_k_sigma <= 0.0 || !p.reject_outliers(omega, lin, options.outlier_k_sigma)) break;
    lin = p.solve_linear(omega);
  }
  if (!lin.ok()) {
    throw InputError("sine fit", "no sine resolvable at " + std::to_string(frequency_hz) +
                                     " Hz: the least-squares problem is singular");
  }
  fill_common(p, lin, omega, r);
  const Eigen::Matrix3d c3 = p.covariance3(omega, lin);
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
  cov.topLeftCorner<3, 3>() = c3;
  fill_uncertainty(cov, lin, p.centre_s(), r);
  r.frequency_u_hz = 0.0;
  r.converged = true;
  r.iterations = 1;
  r.method = SineFitMethod::three_parameter;
  r.low_confidence = r.cycles < options.min_cycles;
  return r;
}

}  // namespace rigtwin::daq
