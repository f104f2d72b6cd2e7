#pragma once
// Posterior sampling for the calibration of a few twin parameters: adaptive Metropolis (Haario,
// Saksman & Tamminen 2001, Bernoulli 7, 223) on several independent chains, with the potential
// scale reduction factor R-hat (Gelman & Rubin 1992, Statist. Sci. 7, 457; split form of Gelman et
// al. 2013, "Bayesian Data Analysis" 3rd ed., Sec. 11.4) as the convergence check, and a
// summary of the kept draws. Deterministic given the seed.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace rigtwin::twin {

/// log of an unnormalised density; -infinity (or NaN) outside the support.
using LogDensity = std::function<double(const Eigen::VectorXd&)>;

struct McmcOptions {
  int chains = 4;
  int steps = 20000;   ///< per chain, burn-in included
  int burn_in = 5000;  ///< steps per chain discarded (the adaptation runs throughout, Haario et al.)
  int thin = 5;        ///< keep every thin-th step after the burn-in
  std::uint64_t seed = 1;
  /// Steps with the fixed initial proposal before the adaptation starts (Haario's t0).
  int adapt_start = 500;
  /// Initial proposal sd per dimension, as a fraction of hi - lo.
  double initial_scale = 0.05;
  int max_start_tries = 10000;  ///< uniform draws in [lo, hi] per chain before giving up on a start
};

struct McmcResult {
  /// Kept draws, one per row: chain 0's kept_per_chain rows, then chain 1's, ...
  Eigen::MatrixXd samples;
  int kept_per_chain = 0;
  double acceptance = 0.0;  ///< accepted fraction of the proposals after the burn-in, all chains
  Eigen::VectorXd rhat;     ///< split R-hat per dimension
  double rhat_max = 0.0;
};

/// Adaptive Metropolis: for the first adapt_start steps a Gaussian random walk with sd
/// initial_scale (hi - lo) per dimension, then the proposal covariance 2.38^2 / d times the
/// chain's running covariance (all its states so far) plus 2.38^2 / d eps diag((hi - lo)^2),
/// eps = 1e-10, which keeps it non-singular (Haario et al. 2001 Eq. 2.1, their eps I
/// scaled by the box so it is unit-free). Each chain starts at a point drawn uniformly in [lo, hi]
/// with a finite log density. lo and hi bound the starts only: the support is the density's.
/// Throws std::invalid_argument for bad shapes or options (lo < hi, chains >= 1, thin >= 1,
/// 0 <= burn_in < steps, >= 4 kept per chain), std::runtime_error when no start is found.
[[nodiscard]] McmcResult sample_posterior(const LogDensity& log_density, const Eigen::VectorXd& lo,
                                          const Eigen::VectorXd& hi, const McmcOptions& options = {});

/// Split R-hat per dimension of `chains` equal blocks of rows of samples (each block cut in two
/// halves, so a drift within a chain shows as well as a disagreement between chains).
[[nodiscard]] Eigen::VectorXd split_rhat(const Eigen::MatrixXd& samples, int chains);

struct PosteriorSummary {
  Eigen::VectorXd mean, sd;  ///< sd with the n - 1 divisor
  Eigen::MatrixXd correlation;
  /// Central intervals from the sample percentiles (16/84 and 2.5/97.5; linear interpolation
  /// between order statistics, Hyndman & Fan 1996 type 7).
  std::vector<std::array<double, 2>> ci68, ci95;
};

/// Throws std::invalid_argument for fewer than 2 rows or a non-finite sample.
[[nodiscard]] PosteriorSummary summarize(const Eigen::MatrixXd& samples);

}  // namespace rigtwin::twin
