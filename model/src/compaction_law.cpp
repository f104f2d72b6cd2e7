// Compaction laws of a vibrated granular bed (Knight et al. 1995; Philippe & Bideau 2002): their
// values and gradients, extrapolation by the delta method, selection by AICc with Akaike weights,
// the model-averaged prediction (Burnham & Anderson 2002, Eq. 4.9) and the settled rule. The
// fit itself is in compaction_fit.cpp.

// GCC 12 with -march=native (AVX-512) warns maybe-uninitialized inside avx512fintrin.h for
// Eigen's vectorised reductions of dynamic-size vectors (norm, dot; the intrinsic's
// self-initialised _mm256_undefined_pd, GCC bug 105593, fixed for 12.3). Off for this file so
// -Werror builds pass; it must precede the includes, the warning's location is in the header.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "compaction_eval.hpp"
#include "input_checks.hpp"
#include "rigtwin/model/compaction_law.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::model {

namespace detail {

double compaction_eval(CompactionLaw law, const double* theta, double t, double* grad) noexcept {
  switch (law) {
    case CompactionLaw::InverseLog: {
      // rho = rho_f - drho / D, D = 1 + B L, L = ln(1 + t / tau).
      const double rho_f = theta[0], drho = theta[1], b = theta[2], tau = theta[3];
      const double l = std::log1p(t / tau);
      const double d = 1.0 + b * l;
      if (grad != nullptr) {
        grad[0] = 1.0;
        grad[1] = -1.0 / d;
        grad[2] = drho * l / (d * d);
        // dL/dtau = -t / (tau (tau + t))
        grad[3] = -drho * b * t / (d * d * tau * (tau + t));
      }
      return rho_f - drho / d;
    }
    case CompactionLaw::StretchedExponential:
    case CompactionLaw::Exponential: {
      // rho = rho_f - (rho_f - rho_0) E, E = exp(-x), x = (t / tau)^beta.
      const double rho_f = theta[0], rho_0 = theta[1], tau = theta[2];
      const bool stretched = law == CompactionLaw::StretchedExponential;
      const double beta = stretched ? theta[3] : 1.0;
      const double ln_ratio = std::log(t) - std::log(tau);
      const double x = std::exp(beta * ln_ratio);
      const double e = std::exp(-x);
      const double amp = rho_f - rho_0;
      if (grad != nullptr) {
        grad[0] = 1.0 - e;
        grad[1] = e;
        grad[2] = -amp * e * beta * x / tau;  // dx/dtau = -beta x / tau
        if (stretched) grad[3] = amp * e * x * ln_ratio;  // dx/dbeta = x ln(t / tau)
      }
      return rho_f - amp * e;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace detail

namespace {

constexpr std::array<std::string_view, 4> kInverseLogNames{"rho_f", "drho", "B", "tau"};
constexpr std::array<std::string_view, 4> kStretchedNames{"rho_f", "rho_0", "tau", "beta"};

void require_param_count(CompactionLaw law, const Eigen::VectorXd& theta) {
  const std::size_t p = parameter_count(law);
  if (static_cast<std::size_t>(theta.size()) != p) {
    throw InputError("params", "law " + std::string(law_name(law)) + " has " + std::to_string(p) +
                                   " parameters, got " + std::to_string(theta.size()));
  }
}

double require_target(double t_target_s) {
  return detail::require_positive(t_target_s, "t_target_s");
}

}  // namespace

std::string_view law_name(CompactionLaw law) noexcept {
  switch (law) {
    case CompactionLaw::InverseLog: return "inverse_log";
    case CompactionLaw::StretchedExponential: return "stretched_exponential";
    case CompactionLaw::Exponential: return "exponential";
  }
  return "unknown";
}

std::size_t parameter_count(CompactionLaw law) noexcept {
  return law == CompactionLaw::Exponential ? 3 : 4;
}

std::span<const std::string_view> parameter_names(CompactionLaw law) noexcept {
  switch (law) {
    case CompactionLaw::InverseLog: return kInverseLogNames;
    case CompactionLaw::StretchedExponential: return kStretchedNames;
    case CompactionLaw::Exponential: return std::span<const std::string_view>(kStretchedNames).first(3);
  }
  return {};
}

double compaction_density(CompactionLaw law, const Eigen::VectorXd& theta, double t_s) {
  require_param_count(law, theta);
  return detail::compaction_eval(law, theta.data(), t_s, nullptr);
}

Eigen::VectorXd compaction_gradient(CompactionLaw law, const Eigen::VectorXd& theta, double t_s) {
  require_param_count(law, theta);
  Eigen::VectorXd g(theta.size());
  detail::compaction_eval(law, theta.data(), t_s, g.data());
  return g;
}

Eigen::VectorXd CompactionFit::standard_errors() const {
  return covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

CompactionSelection select_compaction_law(const CompactionSeries& series,
                                          std::span<const CompactionLaw> laws,
                                          const CompactionFitOptions& options) {
  if (laws.empty()) throw InputError("laws", "expected at least one candidate law");
  CompactionSelection sel;
  sel.fits.reserve(laws.size());
  for (CompactionLaw law : laws) sel.fits.push_back(fit_compaction(series, law, options));

  // A covariance whose diagonal is not > 0 is not one (J^T W J numerically singular: a parameter
  // the data do not see, e.g. a stretched exponential with beta ~ 150, a step): its delta-method
  // u would be 0 and pass for certainty.
  const auto usable = [](const CompactionFit& f) {
    return f.converged && std::isfinite(f.aicc) && f.covariance.allFinite() && f.covariance.size() > 0 &&
           (f.covariance.diagonal().array() > 0.0).all();
  };
  const double inf = std::numeric_limits<double>::infinity();
  double best = inf;
  for (std::size_t i = 0; i < sel.fits.size(); ++i) {
    if (usable(sel.fits[i]) && sel.fits[i].aicc < best) {
      best = sel.fits[i].aicc;
      sel.best = i;
    }
  }
  if (!std::isfinite(best)) {
    std::string why;
    for (const CompactionFit& f : sel.fits) {
      why += (why.empty() ? "" : "; ") + std::string(law_name(f.law)) + ": " +
             (f.message.empty() ? "unusable" : f.message);
    }
    throw InputError("series", "no compaction law could be fitted (" + why + ")");
  }
  double sum = 0.0;
  for (const CompactionFit& f : sel.fits) {
    const double delta = usable(f) ? f.aicc - best : inf;
    sel.delta_aicc.push_back(delta);
    const double w = std::isfinite(delta) ? std::exp(-0.5 * delta) : 0.0;
    sel.weights.push_back(w);
    sum += w;
  }
  for (double& w : sel.weights) w /= sum;
  return sel;
}

CompactionExtrapolation extrapolate(const CompactionFit& fit, double t_target_s) {
  require_target(t_target_s);
  CompactionExtrapolation e;
  e.law = fit.law;
  e.t_s = t_target_s;
  const Eigen::VectorXd g = compaction_gradient(fit.law, fit.params, t_target_s);
  e.rho = fit.density(t_target_s);
  // Delta method: u^2 = g^T C g (JCGM 100:2008 Eq. 13 with the covariance of the fit).
  e.u = std::sqrt(std::max(0.0, g.dot(fit.covariance * g)));
  if (!fit.covariance.allFinite()) e.u = std::numeric_limits<double>::quiet_NaN();
  return e;
}

namespace {

std::string fmt_unidentified(const CompactionPrediction& pr, double t_target_s) {
  std::string why;
  for (const CompactionExtrapolation& e : pr.per_law) {
    why += (why.empty() ? "" : ", ") + std::string(law_name(e.law)) + " u = " + std::to_string(e.u);
  }
  return "no law's extrapolation to " + std::to_string(t_target_s) + " s is identified by the series (" + why +
         "; at most " + std::to_string(cUnidentifiedExtrapolationU) + " counts)";
}

}  // namespace

CompactionPrediction predict_compaction(const CompactionSelection& selection, double t_target_s) {
  require_target(t_target_s);
  CompactionPrediction pr;
  pr.t_s = t_target_s;
  pr.selected = selection.best;
  pr.weights = selection.weights;
  for (const CompactionFit& f : selection.fits) pr.per_law.push_back(extrapolate(f, t_target_s));

  // A law whose extrapolation u is not finite or exceeds cUnidentifiedExtrapolationU says only that
  // the series does not identify it (its parameters run along a ridge, e.g. the inverse-log's
  // B, tau -> inf at fixed B / tau): it carries nothing about rho(T), and its Eq. 4.9 term would
  // swamp the others (a weight of 0.055 at u = 2.2 made a prediction's u 0.09 where the replicas
  // agreed to 5e-4; docs/twin.md "Finite size"). It leaves the average; the others renormalise.
  double kept = 0.0;
  for (std::size_t i = 0; i < pr.per_law.size(); ++i) {
    if (!(pr.per_law[i].u <= cUnidentifiedExtrapolationU)) pr.weights[i] = 0.0;
    kept += pr.weights[i];
  }
  if (!(kept > 0.0)) {
    throw InputError("series", fmt_unidentified(pr, t_target_s));
  }
  for (double& w : pr.weights) w /= kept;
  if (!(pr.weights[pr.selected] > 0.0)) {
    pr.selected = static_cast<std::size_t>(std::max_element(pr.weights.begin(), pr.weights.end()) - pr.weights.begin());
  }
  // Burnham & Anderson 2002: rho_bar = sum w_i rho_i; Eq. 4.9 u = sum w_i sqrt(u_i^2 + (rho_i -
  // rho_bar)^2). Laws of weight 0 (unusable fits) are skipped, so their NaN never enters.
  double mean = 0.0;
  for (std::size_t i = 0; i < pr.per_law.size(); ++i) {
    if (pr.weights[i] > 0.0) mean += pr.weights[i] * pr.per_law[i].rho;
  }
  double u = 0.0;
  for (std::size_t i = 0; i < pr.per_law.size(); ++i) {
    if (!(pr.weights[i] > 0.0)) continue;
    const double d = pr.per_law[i].rho - mean;
    u += pr.weights[i] * std::sqrt(pr.per_law[i].u * pr.per_law[i].u + d * d);
  }
  pr.rho = mean;
  pr.u = u;

  const CompactionExtrapolation& s = pr.per_law[pr.selected];
  double spread = 0.0;
  for (std::size_t i = 0; i < pr.per_law.size(); ++i) {
    if (pr.weights[i] > 1e-3) spread = std::max(spread, std::abs(pr.per_law[i].rho - s.rho));
  }
  pr.u_selected_with_spread = std::sqrt(s.u * s.u + spread * spread);
  return pr;
}

CompactionSettled compaction_settled(std::span<const double> rho, std::size_t window,
                                     double tolerance) {
  if (window < 2) {
    throw InputError("window", "expected at least 2 readings per window, got " + std::to_string(window));
  }
  detail::require_non_negative(tolerance, "tolerance");
  for (std::size_t i = 0; i < rho.size(); ++i) detail::require_finite(rho[i], detail::indexed("rho", i));

  CompactionSettled r;
  if (rho.size() < 2 * window) {
    r.statistic = std::numeric_limits<double>::infinity();
    return r;
  }
  const std::size_t n = rho.size();
  const auto old_w = rho.subspan(n - 2 * window, window);
  const auto new_w = rho.subspan(n - window, window);
  const double wd = static_cast<double>(window);
  const auto mean = [wd](std::span<const double> w) {
    double s = 0.0;
    for (double v : w) s += v;
    return s / wd;
  };
  const double m_old = mean(old_w), m_new = mean(new_w);
  // von Neumann et al. 1941: the mean square successive difference is 2 sigma^2 for white
  // scatter, and a drift d per cycle adds only d^2 to it.
  double ss = 0.0;
  for (std::size_t i = n - 2 * window + 1; i < n; ++i) ss += (rho[i] - rho[i - 1]) * (rho[i] - rho[i - 1]);
  r.mean_change = m_new - m_old;
  r.scatter = std::sqrt(ss / (2.0 * (2.0 * wd - 1.0)));
  r.standard_error = r.scatter * std::sqrt(2.0 / wd);
  // s = 0 means every reading is equal, so the mean change is 0 too.
  r.statistic = r.scatter > 0.0 ? std::abs(r.mean_change) / r.scatter : 0.0;
  r.settled = r.statistic <= tolerance;
  return r;
}

}  // namespace rigtwin::model
