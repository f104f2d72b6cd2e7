// Adaptive Metropolis, R-hat and the posterior summary (see mcmc.hpp).
#include "rigtwin/twin/mcmc.hpp"
#include "rigtwin/twin/seed_mix.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace rigtwin::twin {
namespace {

/// One independent-looking seed per chain from (seed, chain) (seed_mix.hpp).
std::uint64_t mc_chain_seed(std::uint64_t seed, std::uint64_t chain) { return mix_seed(seed, chain + 1); }

double mc_log_density(const LogDensity& f, const Eigen::VectorXd& x) {
  const double v = f(x);
  return std::isnan(v) ? -std::numeric_limits<double>::infinity() : v;
}

/// One chain: its kept draws into rows [row0, row0 + kept) of out; returns the accepted count after the burn-in.
long mc_run_chain(const LogDensity& log_density, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                  const McmcOptions& options, std::uint64_t chain, Eigen::MatrixXd& out, Eigen::Index row0) {
  const Eigen::Index d = lo.size();
  std::mt19937_64 rng(mc_chain_seed(options.seed, chain));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);

  Eigen::VectorXd x(d);
  double lp = -std::numeric_limits<double>::infinity();
  for (int t = 0; t < options.max_start_tries && !std::isfinite(lp); ++t) {
    for (Eigen::Index k = 0; k < d; ++k) x(k) = lo(k) + unit(rng) * (hi(k) - lo(k));
    lp = mc_log_density(log_density, x);
    if (lp == std::numeric_limits<double>::infinity())
      throw std::runtime_error("sample_posterior: log density is +inf");
  }
  if (!std::isfinite(lp))
    throw std::runtime_error("sample_posterior: no start with a finite log density in [lo, hi] after " +
                             std::to_string(options.max_start_tries) + " tries");

  // Haario et al. 2001: s_d = 2.4^2 / d (here 2.38^2 / d, Gelman, Roberts & Gilks 1996's optimum
  // for Gaussian targets), C_t = s_d Cov(X_0..X_{t-1}) + s_d eps I after t0 steps.
  const double sd_scale = 2.38 * 2.38 / static_cast<double>(d);
  const Eigen::ArrayXd width = hi - lo;
  const Eigen::VectorXd eps = sd_scale * 1e-10 * width.square();
  Eigen::MatrixXd chol = (options.initial_scale * width).matrix().asDiagonal();
  Eigen::VectorXd mean = x;                          // running mean of the states (Welford)
  Eigen::MatrixXd m2 = Eigen::MatrixXd::Zero(d, d);  // running sum of centred outer products
  long count = 1, accepted = 0;
  Eigen::Index kept = 0;
  Eigen::VectorXd z(d);
  for (int step = 0; step < options.steps; ++step) {
    if (step >= options.adapt_start && count > d + 1) {
      Eigen::MatrixXd c = sd_scale * m2 / static_cast<double>(count - 1);
      c.diagonal() += eps;
      const Eigen::LLT<Eigen::MatrixXd> llt(c);
      if (llt.info() == Eigen::Success) chol = llt.matrixL();
    }
    for (Eigen::Index k = 0; k < d; ++k) z(k) = normal(rng);
    const Eigen::VectorXd y = x + chol * z;
    const double lq = mc_log_density(log_density, y);
    // Metropolis (symmetric proposal): accept with probability min(1, p(y) / p(x)).
    const double log_u = std::log(unit(rng));
    const bool accept = lq > -std::numeric_limits<double>::infinity() && log_u < lq - lp;
    if (accept) {
      x = y;
      lp = lq;
    }
    if (step >= options.burn_in) {
      accepted += accept ? 1 : 0;
      if ((step - options.burn_in) % options.thin == 0) out.row(row0 + kept++) = x.transpose();
    }
    ++count;
    const Eigen::VectorXd delta = x - mean;
    mean += delta / static_cast<double>(count);
    m2 += delta * (x - mean).transpose();
  }
  return accepted;
}

/// Percentile p (0..1) of sorted values, Hyndman & Fan type 7.
double mc_percentile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

Eigen::VectorXd split_rhat(const Eigen::MatrixXd& samples, int chains) {
  if (chains < 1 || samples.rows() % chains != 0 || samples.rows() / chains < 4)
    throw std::invalid_argument("split_rhat: need >= 4 rows per chain, in equal blocks");
  const Eigen::Index per_chain = samples.rows() / chains, half = per_chain / 2;
  const Eigen::Index m = 2 * chains;
  const auto n = static_cast<double>(half);
  Eigen::VectorXd rhat(samples.cols());
  for (Eigen::Index k = 0; k < samples.cols(); ++k) {
    // Gelman et al. 2013 Eq. 11.2-11.4: B/n = var of the chain means, W = mean within-chain variance,
    // var+ = (n - 1)/n W + B/n, R-hat = sqrt(var+ / W). An odd middle draw per chain is dropped.
    Eigen::VectorXd means(m), vars(m);
    for (Eigen::Index c = 0; c < m; ++c) {
      const Eigen::Index start = (c / 2) * per_chain + (c % 2) * (per_chain - half);
      const Eigen::VectorXd part = samples.col(k).segment(start, half);
      means(c) = part.mean();
      vars(c) = (part.array() - means(c)).square().sum() / (n - 1.0);
    }
    const double w = vars.mean();
    const double b_over_n = (means.array() - means.mean()).square().sum() / static_cast<double>(m - 1);
    rhat(k) = w > 0.0 ? std::sqrt(((n - 1.0) / n * w + b_over_n) / w) : 1.0;
  }
  return rhat;
}

McmcResult sample_posterior(const LogDensity& log_density, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                            const McmcOptions& options) {
  if (!log_density) throw std::invalid_argument("sample_posterior: no density");
  if (lo.size() < 1 || lo.size() != hi.size() || !lo.allFinite() || !hi.allFinite() || !(lo.array() < hi.array()).all())
    throw std::invalid_argument("sample_posterior: lo, hi must be finite, of one size, lo < hi");
  if (options.chains < 1 || options.thin < 1 || options.burn_in < 0 || options.steps <= options.burn_in ||
      options.adapt_start < 0 || !(options.initial_scale > 0.0) || options.max_start_tries < 1)
    throw std::invalid_argument("sample_posterior: bad options");
  const int kept = (options.steps - options.burn_in + options.thin - 1) / options.thin;
  if (kept < 4) throw std::invalid_argument("sample_posterior: fewer than 4 kept draws per chain");

  McmcResult result;
  result.kept_per_chain = kept;
  result.samples.resize(static_cast<Eigen::Index>(kept) * options.chains, lo.size());
  long accepted = 0;
  for (int c = 0; c < options.chains; ++c)
    accepted += mc_run_chain(log_density, lo, hi, options, static_cast<std::uint64_t>(c), result.samples,
                             static_cast<Eigen::Index>(c) * kept);
  result.acceptance =
      static_cast<double>(accepted) / (static_cast<double>(options.steps - options.burn_in) * options.chains);
  result.rhat = split_rhat(result.samples, options.chains);
  result.rhat_max = result.rhat.maxCoeff();
  return result;
}

PosteriorSummary summarize(const Eigen::MatrixXd& samples) {
  if (samples.rows() < 2 || samples.cols() < 1 || !samples.allFinite())
    throw std::invalid_argument("summarize: needs >= 2 finite rows");
  const Eigen::Index n = samples.rows(), d = samples.cols();
  PosteriorSummary s;
  s.mean = samples.colwise().mean().transpose();
  const Eigen::MatrixXd centred = samples.rowwise() - s.mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(n - 1);
  s.sd = cov.diagonal().cwiseSqrt();
  s.correlation.resize(d, d);
  for (Eigen::Index i = 0; i < d; ++i)
    for (Eigen::Index j = 0; j < d; ++j)
      s.correlation(i, j) = s.sd(i) > 0.0 && s.sd(j) > 0.0 ? cov(i, j) / (s.sd(i) * s.sd(j)) : (i == j ? 1.0 : 0.0);
  for (Eigen::Index k = 0; k < d; ++k) {
    std::vector<double> v(samples.col(k).data(), samples.col(k).data() + n);
    std::sort(v.begin(), v.end());
    s.ci68.push_back({mc_percentile(v, 0.16), mc_percentile(v, 0.84)});
    s.ci95.push_back({mc_percentile(v, 0.025), mc_percentile(v, 0.975)});
  }
  return s;
}

}  // namespace rigtwin::twin
