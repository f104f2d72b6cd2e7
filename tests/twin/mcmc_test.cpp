// Adaptive Metropolis (twin/mcmc.hpp; Haario, Saksman & Tamminen 2001) on targets with known
// moments, the split R-hat (Gelman & Rubin 1992; Gelman et al. 2013 Sec. 11.4) and the summary.
#include "rigtwin/twin/mcmc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace rigtwin::twin {
namespace {

/// Monte Carlo standard error of the mean of column k by batch means (Flegal & Jones 2010): each
/// chain's kept draws cut into batches of 100, SE = sd(batch means) / sqrt(batches). The kept draws
/// are autocorrelated, so sd / sqrt(n) would understate it.
double mct_batch_mean_se(const McmcResult& r, Eigen::Index k, int chains) {
  const int per_batch = 100, per_chain_batches = r.kept_per_chain / per_batch;
  Eigen::VectorXd means(chains * per_chain_batches);
  for (int c = 0; c < chains; ++c)
    for (int b = 0; b < per_chain_batches; ++b)
      means(c * per_chain_batches + b) =
          r.samples.col(k).segment(static_cast<Eigen::Index>(c) * r.kept_per_chain + b * per_batch, per_batch).mean();
  const double sd = std::sqrt((means.array() - means.mean()).square().sum() / static_cast<double>(means.size() - 1));
  return sd / std::sqrt(static_cast<double>(means.size()));
}

// A correlated 2-D Gaussian, mean (1, -1), sd (1, 2), rho 0.8: the defaults (4 chains x 20000
// steps, 5000 burn-in, thin 5: 12000 kept draws) recover its moments.
TEST(Mcmc, CorrelatedGaussian) {
  const Eigen::Vector2d mu(1.0, -1.0), sd(1.0, 2.0);
  const double rho = 0.8;
  const LogDensity log_density = [&](const Eigen::VectorXd& x) {
    const double a = (x(0) - mu(0)) / sd(0), b = (x(1) - mu(1)) / sd(1);
    return -(a * a - 2.0 * rho * a * b + b * b) / (2.0 * (1.0 - rho * rho));
  };
  const Eigen::Vector2d lo = mu - 4.0 * sd, hi = mu + 4.0 * sd;
  const McmcResult r = sample_posterior(log_density, lo, hi);
  ASSERT_EQ(r.samples.rows(), 4 * 3000);
  EXPECT_LT(r.rhat_max, 1.05);
  EXPECT_GT(r.acceptance, 0.15);  // Gelman et al. 1996: ~0.35 for d = 2 at the optimal scale
  EXPECT_LT(r.acceptance, 0.6);
  const PosteriorSummary s = summarize(r.samples);
  for (Eigen::Index k = 0; k < 2; ++k) {
    EXPECT_NEAR(s.mean(k), mu(k), 4.0 * mct_batch_mean_se(r, k, 4)) << k;
    EXPECT_NEAR(s.sd(k), sd(k), 0.1 * sd(k)) << k;
  }
  EXPECT_NEAR(s.correlation(0, 1), rho, 0.05);
  EXPECT_DOUBLE_EQ(s.correlation(0, 0), 1.0);
}

// The 95 % interval of a standard normal is +-1.959964; 68 %: 16th/84th percentiles at +-0.994458.
TEST(Mcmc, StandardNormalIntervals) {
  const LogDensity log_density = [](const Eigen::VectorXd& x) { return -0.5 * x(0) * x(0); };
  McmcOptions options;
  options.seed = 2;
  const McmcResult r =
      sample_posterior(log_density, Eigen::VectorXd::Constant(1, -3.0), Eigen::VectorXd::Constant(1, 3.0), options);
  const PosteriorSummary s = summarize(r.samples);
  EXPECT_NEAR(s.ci95[0][0], -1.959964, 0.1);
  EXPECT_NEAR(s.ci95[0][1], 1.959964, 0.1);
  EXPECT_NEAR(s.ci68[0][0], -0.994458, 0.06);
  EXPECT_NEAR(s.ci68[0][1], 0.994458, 0.06);
  EXPECT_LT(r.rhat_max, 1.05);
}

// A uniform prior on [0, 1]^2 (-inf outside) times a Gaussian likelihood centred outside the box:
// every draw stays inside; x0 alone is N(0, 1) truncated to [0, 1]: mean
// (phi(0) - phi(1)) / (Phi(1) - 1/2) = 0.459862.
TEST(Mcmc, BoxTruncatedDensityStaysInside) {
  const LogDensity log_density = [](const Eigen::VectorXd& x) {
    if ((x.array() < 0.0).any() || (x.array() > 1.0).any()) return -std::numeric_limits<double>::infinity();
    return -0.5 * x(0) * x(0) - 0.5 * (x(1) - 1.5) * (x(1) - 1.5) / 0.25;
  };
  McmcOptions options;
  options.seed = 3;
  const McmcResult r = sample_posterior(log_density, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(), options);
  EXPECT_GE(r.samples.minCoeff(), 0.0);
  EXPECT_LE(r.samples.maxCoeff(), 1.0);
  EXPECT_LT(r.rhat_max, 1.05);
  const PosteriorSummary s = summarize(r.samples);
  EXPECT_NEAR(s.mean(0), 0.459862, 4.0 * mct_batch_mean_se(r, 0, 4));
}

TEST(Mcmc, DensityInfiniteEverywhereThrows) {
  const LogDensity nowhere = [](const Eigen::VectorXd&) { return -std::numeric_limits<double>::infinity(); };
  McmcOptions options;
  options.max_start_tries = 200;
  EXPECT_THROW((void)sample_posterior(nowhere, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(), options),
               std::runtime_error);
  const LogDensity flat = [](const Eigen::VectorXd&) { return 0.0; };
  EXPECT_THROW((void)sample_posterior(flat, Eigen::Vector2d::Ones(), Eigen::Vector2d::Zero()), std::invalid_argument);
  options.burn_in = options.steps;
  EXPECT_THROW((void)sample_posterior(flat, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(), options),
               std::invalid_argument);
}

TEST(Mcmc, SameSeedSameDraws) {
  const LogDensity log_density = [](const Eigen::VectorXd& x) { return -0.5 * x.squaredNorm(); };
  McmcOptions options;
  options.steps = 3000;
  options.burn_in = 1000;
  options.seed = 9;
  const auto a =
      sample_posterior(log_density, Eigen::Vector3d::Constant(-2.0), Eigen::Vector3d::Constant(2.0), options);
  const auto b =
      sample_posterior(log_density, Eigen::Vector3d::Constant(-2.0), Eigen::Vector3d::Constant(2.0), options);
  EXPECT_EQ(a.samples, b.samples);
  options.seed = 10;
  EXPECT_NE(
      sample_posterior(log_density, Eigen::Vector3d::Constant(-2.0), Eigen::Vector3d::Constant(2.0), options).samples,
      a.samples);
}

// Split R-hat: ~1 for i.i.d. blocks, large for two chains at different places or a drifting chain.
TEST(Mcmc, SplitRhatFlagsDisagreement) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd x(2000, 1);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = normal(rng);
  EXPECT_LT(split_rhat(x, 2)(0), 1.01);
  Eigen::MatrixXd apart = x;
  apart.bottomRows(1000).array() += 3.0;
  EXPECT_GT(split_rhat(apart, 2)(0), 1.5);
  Eigen::MatrixXd drift = x;
  for (Eigen::Index i = 0; i < drift.rows(); ++i) drift(i, 0) += 4.0 * static_cast<double>(i % 1000) / 1000.0;
  EXPECT_GT(split_rhat(drift, 2)(0), 1.2);  // both chains drift alike: only the split sees it
}

// Type-7 percentiles of 0, 1, ..., 100 are the percentages themselves.
TEST(Mcmc, SummaryPercentilesAndMoments) {
  Eigen::MatrixXd x(101, 2);
  for (int i = 0; i <= 100; ++i) {
    x(i, 0) = i;
    x(i, 1) = -2.0 * i;
  }
  const PosteriorSummary s = summarize(x);
  EXPECT_NEAR(s.ci95[0][0], 2.5, 1e-12);
  EXPECT_NEAR(s.ci95[0][1], 97.5, 1e-12);
  EXPECT_NEAR(s.ci68[0][0], 16.0, 1e-12);
  EXPECT_NEAR(s.ci68[1][1], -32.0, 1e-12);
  EXPECT_NEAR(s.mean(0), 50.0, 1e-12);
  EXPECT_NEAR(s.sd(0), std::sqrt(101.0 * 102.0 / 12.0), 1e-9);  // discrete uniform, n - 1 divisor
  EXPECT_NEAR(s.correlation(0, 1), -1.0, 1e-12);
  EXPECT_THROW((void)summarize(x.topRows(1)), std::invalid_argument);
}

}  // namespace
}  // namespace rigtwin::twin
