// Weighted nonlinear least-squares fit of a compaction law (see compaction_law.hpp): input
// checks, starting values from a (tau x B | beta) grid solved by linear least squares, a
// hand-written Levenberg-Marquardt from the best few grid points, then the covariance
// (J^T W J)^-1 (scaled by s^2 when sigma is estimated) and AIC / AICc / BIC.

// GCC 12 with -march=native (AVX-512) warns maybe-uninitialized inside avx512fintrin.h for
// Eigen's vectorised reductions of dynamic-size vectors (norm, dot; the intrinsic's
// self-initialised _mm256_undefined_pd, GCC bug 105593, fixed for 12.3). Off for this file so
// -Werror builds pass; it must precede the includes, the warning's location is in the header.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "compaction_eval.hpp"
#include "input_checks.hpp"
#include "rigtwin/model/compaction_law.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::model {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// The data as LM sees them: residual r_n = sw_n (y_n - rho(t_n)), sw_n = sqrt(w_n).
struct Problem {
  CompactionLaw law;
  const std::vector<double>& t;
  const std::vector<double>& y;
  std::vector<double> sw;
  std::size_t p;
};

// Search variables u: the two density parameters as they are, every later parameter (B, tau,
// beta) as its logarithm, so it stays > 0.
VectorXd to_theta(const VectorXd& u) {
  VectorXd theta = u;
  for (Eigen::Index j = 2; j < u.size(); ++j) theta[j] = std::exp(u[j]);
  return theta;
}

/// Weighted SSR at u; fills r and, when a != nullptr, A = d(sw rho) / du (so r(u + d) ~ r - A d).
double residuals(const Problem& pb, const VectorXd& u, VectorXd& r, MatrixXd* a) {
  const VectorXd theta = to_theta(u);
  const std::size_t n = pb.t.size();
  r.resize(static_cast<Eigen::Index>(n));
  if (a != nullptr) a->resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(pb.p));
  std::array<double, 4> g{};
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    const double f = detail::compaction_eval(pb.law, theta.data(), pb.t[i], a ? g.data() : nullptr);
    r[ii] = pb.sw[i] * (pb.y[i] - f);
    if (a != nullptr) {
      for (std::size_t j = 0; j < pb.p; ++j) {
        const auto jj = static_cast<Eigen::Index>(j);
        (*a)(ii, jj) = pb.sw[i] * g[j] * (j >= 2 ? theta[jj] : 1.0);  // d theta_j / d u_j
      }
    }
  }
  const double ssr = r.squaredNorm();
  return std::isfinite(ssr) ? ssr : std::numeric_limits<double>::infinity();
}

struct LmRun {
  VectorXd u;
  double ssr = std::numeric_limits<double>::infinity();
  bool converged = false;
  int iterations = 0;
  std::string message;
};

/// Column norms by a plain loop: GCC 12 at -O3 -march=native warns maybe-uninitialized inside
/// Eigen's AVX-512 partial reduction a.colwise().norm(), an error under -Werror.
VectorXd column_norms(const MatrixXd& a) {
  VectorXd c(a.cols());
  for (Eigen::Index j = 0; j < a.cols(); ++j) c[j] = a.col(j).norm();
  return c;
}

/// Largest cosine between the residual vector and a column of A: 0 at a stationary point.
double gradient_cosine(const MatrixXd& a, const VectorXd& r) {
  const double rn = r.norm();
  if (rn == 0.0) return 0.0;
  const VectorXd g = a.transpose() * r;
  double worst = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    const double cn = a.col(j).norm();
    if (cn > 0.0) worst = std::max(worst, std::abs(g[j]) / (cn * rn));
  }
  return worst;
}

/// Levenberg-Marquardt: steps from [A; sqrt(lambda) D] d = [r; 0] (by QR, not normal equations),
/// D = Marquardt's column scaling, lambda updated after Nielsen (1999). Converged when the
/// residual is orthogonal to the Jacobian (cosine <= 1e-10), when the linear model predicts a
/// relative SSR decrease <= 1e-14, when the SSR is at round-off of the data, or when steps
/// shrink below 1e-12 of |u| with the cosine <= 1e-6.
LmRun levenberg_marquardt(const Problem& pb, VectorXd u, int max_iterations, double ssr_floor) {
  LmRun run;
  VectorXd r, r_new;
  MatrixXd a;
  double ssr = residuals(pb, u, r, &a);
  if (!std::isfinite(ssr)) {
    run.message = "non-finite residuals at the start";
    return run;
  }
  const Eigen::Index p = a.cols();
  double lambda = 1e-3, nu = 2.0;
  const auto done = [&](bool ok, std::string why) {
    run.u = u;
    run.ssr = ssr;
    run.converged = ok;
    run.message = std::move(why);
    return run;
  };
  for (int it = 1; it <= max_iterations; ++it) {
    run.iterations = it;
    if (ssr <= ssr_floor || gradient_cosine(a, r) <= 1e-10) return done(true, "");
    VectorXd dscale = column_norms(a);
    const double dmax = std::max(dscale.maxCoeff(), std::numeric_limits<double>::min());
    dscale = dscale.cwiseMax(1e-12 * dmax);
    // A = Q R once per Jacobian; each damping then solves the 2p x p [R; sqrt(lambda) D] d =
    // [Q^T r; 0] (MINPACK's arrangement), the same least-squares problem as [A; sqrt(lambda) D].
    const Eigen::HouseholderQR<MatrixXd> qr(a);
    const MatrixXd rr = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
    const VectorXd qtr = (qr.householderQ().transpose() * r).head(p);
    bool accepted = false;
    while (!accepted) {
      MatrixXd aug = MatrixXd::Zero(2 * p, p);
      aug.topRows(p) = rr;
      aug.bottomRows(p) = (std::sqrt(lambda) * dscale).asDiagonal();
      VectorXd rhs = VectorXd::Zero(2 * p);
      rhs.head(p) = qtr;
      const VectorXd d = aug.colPivHouseholderQr().solve(rhs);
      // Predicted decrease of the linear model, without cancellation:
      // |r|^2 - |r - A d|^2 = |A d|^2 + 2 lambda |D d|^2, |A d| = |R d|.
      const double pred = (rr * d).squaredNorm() + 2.0 * lambda * dscale.cwiseProduct(d).squaredNorm();
      if (!(pred > 1e-14 * ssr)) return done(true, "");
      const VectorXd u_new = u + d;
      const double ssr_new = residuals(pb, u_new, r_new, nullptr);
      const double ratio = (ssr - ssr_new) / pred;
      const bool tiny_step = d.norm() <= 1e-12 * (u.norm() + 1e-12);
      if (std::isfinite(ssr_new) && ratio > 0.0) {
        const double old = ssr;
        u = u_new;
        ssr = residuals(pb, u, r, &a);
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
        nu = 2.0;
        accepted = true;
        if (tiny_step || old - ssr <= 1e-15 * old) {
          if (gradient_cosine(a, r) <= 1e-6) return done(true, "");
        }
      } else {
        lambda *= nu;
        nu *= 2.0;
        if (tiny_step || lambda > 1e16) {
          if (gradient_cosine(a, r) <= 1e-6) return done(true, "");
          return done(false, "Levenberg-Marquardt stalled (damping " + detail::format_number(lambda) +
                                 ") away from a stationary point");
        }
      }
    }
  }
  return done(false, "no convergence in " + std::to_string(max_iterations) + " iterations");
}

void check_series(const CompactionSeries& s, std::size_t k) {
  const std::size_t n = s.t_s.size();
  if (s.rho.size() != n) {
    throw InputError("rho", "expected one value per time (" + std::to_string(n) + "), got " +
                                std::to_string(s.rho.size()));
  }
  if (!s.sigma.empty() && s.sigma.size() != n) {
    throw InputError("sigma", "expected none or one per time (" + std::to_string(n) + "), got " +
                                  std::to_string(s.sigma.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    detail::require_positive(s.t_s[i], detail::indexed("t_s", i));
    if (i > 0 && !(s.t_s[i] > s.t_s[i - 1])) {
      throw InputError(detail::indexed("t_s", i),
                       "times must increase strictly, got " + detail::format_number(s.t_s[i]) +
                           " after " + detail::format_number(s.t_s[i - 1]));
    }
    detail::require_finite(s.rho[i], detail::indexed("rho", i));
    if (!s.sigma.empty()) detail::require_positive(s.sigma[i], detail::indexed("sigma", i));
  }
  if (n < k + 2) {
    throw InputError("t_s", "expected at least " + std::to_string(k + 2) + " points (K = " +
                                std::to_string(k) + " fitted parameters + 2), got " + std::to_string(n));
  }
}

struct Start {
  double ssr;
  VectorXd u;
};

/// Grid of starting points: for each tau (log grid) and each B (inverse-log) or beta (stretched),
/// the two density parameters by weighted linear least squares on the basis {1, phi(t)}; per
/// tau the best secondary value; the `count` best taus.
std::vector<Start> grid_starts(const Problem& pb, std::size_t tau_grid, std::size_t count) {
  static constexpr std::array<double, 6> kB{0.03, 0.1, 0.3, 1.0, 3.0, 10.0};
  static constexpr std::array<double, 6> kBeta{0.3, 0.45, 0.6, 0.8, 1.0, 1.3};
  static constexpr std::array<double, 1> kOne{1.0};
  const std::span<const double> second = pb.law == CompactionLaw::InverseLog ? std::span<const double>(kB)
                                         : pb.law == CompactionLaw::StretchedExponential
                                             ? std::span<const double>(kBeta)
                                             : std::span<const double>(kOne);
  const std::size_t n = pb.t.size();
  const double lo = pb.t.front() / 10.0, hi = 3.0 * pb.t.back();
  std::vector<Start> starts;
  std::vector<double> phi(n);
  for (std::size_t k = 0; k < tau_grid; ++k) {
    const double frac = tau_grid == 1 ? 0.5 : static_cast<double>(k) / static_cast<double>(tau_grid - 1);
    const double tau = lo * std::pow(hi / lo, frac);
    Start best{std::numeric_limits<double>::infinity(), VectorXd()};
    for (double s2 : second) {
      double sw = 0, sp = 0, spp = 0, sy = 0, spy = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double t = pb.t[i];
        phi[i] = pb.law == CompactionLaw::InverseLog ? 1.0 / (1.0 + s2 * std::log1p(t / tau))
                                                     : std::exp(-std::pow(t / tau, s2));
        const double w = pb.sw[i] * pb.sw[i];
        sw += w;
        sp += w * phi[i];
        spp += w * phi[i] * phi[i];
        sy += w * pb.y[i];
        spy += w * phi[i] * pb.y[i];
      }
      const double det = sw * spp - sp * sp;
      if (!(det > 1e-12 * sw * spp)) continue;  // phi ~ constant on the data: no information
      const double c = (sw * spy - sp * sy) / det;
      const double a0 = (sy - c * sp) / sw;
      double ssr = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double e = pb.sw[i] * (pb.y[i] - a0 - c * phi[i]);
        ssr += e * e;
      }
      if (!(ssr < best.ssr)) continue;
      VectorXd u(static_cast<Eigen::Index>(pb.p));
      // inverse-log: rho = rho_f - drho phi; stretched: rho = rho_f - (rho_f - rho_0) phi.
      u[0] = a0;
      u[1] = pb.law == CompactionLaw::InverseLog ? -c : a0 + c;
      if (pb.law == CompactionLaw::InverseLog) {
        u[2] = std::log(s2);
        u[3] = std::log(tau);
      } else {
        u[2] = std::log(tau);
        if (pb.p == 4) u[3] = std::log(s2);
      }
      best = {ssr, u};
    }
    if (std::isfinite(best.ssr)) starts.push_back(std::move(best));
  }
  std::sort(starts.begin(), starts.end(), [](const Start& x, const Start& y) { return x.ssr < y.ssr; });
  if (starts.size() > count) starts.resize(count);
  return starts;
}

}  // namespace

CompactionFit fit_compaction(const CompactionSeries& series, CompactionLaw law,
                             const CompactionFitOptions& options) {
  if (options.tau_grid == 0 || options.starts == 0 || options.max_iterations < 1) {
    throw InputError("options", "tau_grid and starts must be >= 1 and max_iterations >= 1");
  }
  CompactionFit fit;
  fit.law = law;
  fit.p = parameter_count(law);
  fit.sigma_estimated = series.sigma.empty() || !series.absolute_sigma;
  fit.k = fit.p + (fit.sigma_estimated ? 1 : 0);
  check_series(series, fit.k);
  fit.n = series.t_s.size();

  Problem pb{law, series.t_s, series.rho, std::vector<double>(fit.n, 1.0), fit.p};
  if (!series.sigma.empty()) {
    for (std::size_t i = 0; i < fit.n; ++i) pb.sw[i] = 1.0 / series.sigma[i];
  }
  double scale2 = 0.0;  // sum w y^2: SSR below 1e-28 of it is round-off of the data
  for (std::size_t i = 0; i < fit.n; ++i) scale2 += pb.sw[i] * pb.sw[i] * series.rho[i] * series.rho[i];

  LmRun best;
  const std::vector<Start> starts = grid_starts(pb, options.tau_grid, options.starts);
  for (const Start& s : starts) {
    LmRun run = levenberg_marquardt(pb, s.u, options.max_iterations, 1e-28 * scale2);
    const bool better = (run.converged && !best.converged) ||
                        (run.converged == best.converged && run.ssr < best.ssr);
    if (better) best = std::move(run);
  }
  const double nd = static_cast<double>(fit.n), pd = static_cast<double>(fit.p);
  const double kd = static_cast<double>(fit.k);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (best.u.size() == 0) {
    fit.params = VectorXd::Constant(static_cast<Eigen::Index>(fit.p), nan);
    fit.covariance = MatrixXd::Constant(fit.params.size(), fit.params.size(), nan);
    fit.ssr = fit.residual_variance = fit.aic = fit.aicc = fit.bic = nan;
    fit.message = "no usable starting point (the data carry no curvature on the tau grid)";
    return fit;
  }
  fit.params = to_theta(best.u);
  fit.ssr = best.ssr;
  fit.converged = best.converged;
  fit.iterations = best.iterations;
  fit.message = best.message;
  fit.residual_variance = fit.ssr / (nd - pd);

  // Covariance in the natural parameters: (J^T W J)^-1, J = d rho / d theta, with the columns
  // scaled to unit norm before the inversion (tau and B live on other scales than rho_f).
  MatrixXd jw(static_cast<Eigen::Index>(fit.n), static_cast<Eigen::Index>(fit.p));
  std::array<double, 4> g{};
  for (std::size_t i = 0; i < fit.n; ++i) {
    detail::compaction_eval(law, fit.params.data(), series.t_s[i], g.data());
    for (std::size_t j = 0; j < fit.p; ++j) {
      jw(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = pb.sw[i] * g[j];
    }
  }
  const VectorXd cn = column_norms(jw);
  const Eigen::JacobiSVD<MatrixXd> svd(jw * cn.cwiseInverse().asDiagonal(),
                                       Eigen::ComputeThinV);
  const VectorXd sv = svd.singularValues();
  if (!cn.allFinite() || (cn.array() <= 0.0).any() || !(sv[sv.size() - 1] > 1e-13 * sv[0])) {
    fit.covariance = MatrixXd::Constant(fit.params.size(), fit.params.size(), nan);
    if (fit.message.empty()) fit.message = "J^T W J is singular: parameters not identifiable from these data";
  } else {
    const MatrixXd vs = svd.matrixV() * sv.cwiseInverse().asDiagonal();
    const MatrixXd inv_scaled = vs * vs.transpose();
    fit.covariance = cn.cwiseInverse().asDiagonal() * inv_scaled * cn.cwiseInverse().asDiagonal();
    if (fit.sigma_estimated) fit.covariance *= fit.residual_variance;
  }

  // A failed fit whose asymptote ran away from the data: say so, it is the usual cause (a
  // series still straight in t^beta or in ln t, not yet bending towards its plateau).
  if (!fit.converged || !fit.covariance.allFinite()) {
    const auto [lo, hi] = std::minmax_element(series.rho.begin(), series.rho.end());
    const double range = *hi - *lo, end = fit.density(series.t_s.back());
    if (!(std::abs(fit.params[0] - end) <= 10.0 * range)) {
      fit.message = "rho_f ran off to " + detail::format_number(fit.params[0]) +
                    ", more than 10 data ranges from the last fitted value: the series does not "
                    "bend towards a plateau yet, so its asymptote is not identified (" + fit.message + ")";
    }
  }

  // Least-squares AIC (Burnham & Anderson 2002 Sec. 2.2), constants common to all laws dropped.
  const double fit_term = fit.sigma_estimated
                              ? nd * std::log(std::max(fit.ssr, std::numeric_limits<double>::min()) / nd)
                              : fit.ssr;
  fit.aic = fit_term + 2.0 * kd;
  fit.aicc = fit.aic + 2.0 * kd * (kd + 1.0) / (nd - kd - 1.0);
  fit.bic = fit_term + kd * std::log(nd);
  return fit;
}

}  // namespace rigtwin::model
