// The Gaussian-process surrogate (twin/gaussian_process.hpp) against closed forms of Rasmussen &
// Williams 2006 (R&W) and against brute force: no database, no DEM.
#include "rigtwin/twin/gaussian_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace rigtwin::twin {
namespace {

double gpt_sin2pi(double x) { return std::sin(2.0 * std::numbers::pi * x); }

/// Matern-5/2 covariance written out (R&W Eq. 4.17 with nu = 5/2), independent of the library's.
double gpt_matern52(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const GpHyperparameters& h) {
  const double r = ((a - b).array() / h.lengths.array()).matrix().norm();
  return h.signal_var * (1.0 + std::sqrt(5.0) * r + 5.0 * r * r / 3.0) * std::exp(-std::sqrt(5.0) * r);
}

/// n stratified points in [0,1]^d (a Latin hypercube of our own, so this test needs no bayes_opt).
Eigen::MatrixXd gpt_design(int n, int d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd x(n, d);
  for (int k = 0; k < d; ++k) {
    std::vector<int> perm(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    for (int i = 0; i < n; ++i) x(i, k) = (perm[static_cast<std::size_t>(i)] + unit(rng)) / n;
  }
  return x;
}

// A smooth function from 12 noise-free points (R&W Sec. 2.2): at 49 unseen points the posterior
// mean is close and the error lies within 3 posterior sd (+ a 1e-4 floor for round-off).
TEST(GaussianProcess, InterpolatesSineAndItsSdCoversTheError) {
  Eigen::MatrixXd x(12, 1);
  Eigen::VectorXd y(12);
  for (int i = 0; i < 12; ++i) {
    x(i, 0) = (i + 0.5) / 12.0;
    y(i) = gpt_sin2pi(x(i, 0));
  }
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(12));
  double max_err = 0.0;
  for (int j = 0; j < 49; ++j) {
    const double xj = (j + 1) / 50.0;
    const GpPoint p = gp.predict(Eigen::VectorXd::Constant(1, xj));
    const double err = std::abs(p.mean - gpt_sin2pi(xj));
    max_err = std::max(max_err, err);
    EXPECT_LE(err, 3.0 * std::sqrt(p.var) + 1e-4) << "x = " << xj;
  }
  EXPECT_LT(max_err, 0.02);
  // At an observed point the noise-free GP interpolates: the nugget is at its floor (1e-6 standardized).
  EXPECT_NEAR(gp.predict(x.row(3).transpose()).mean, y(3), 1e-3);
}

// Known noise (sd 0.1, stated exactly) explains the scatter, so the ML nugget sits at (or near) its
// floor; with the noise left unstated the nugget takes it over instead. The ML nugget is a noisy
// estimate (it soaks up a sample's chance excess over 0.01; relative sd of a 60-point variance is
// ~18 %), so over 8 noise seeds: at least half at the floor (< 1e-5, the floor being 1e-6 var(y)),
// all below 0.2 x 0.01, and the unstated-noise nugget within a factor 1.5 of 0.01 in each.
TEST(GaussianProcess, KnownNoiseLeavesTheNuggetNearItsFloor) {
  const int n = 60;
  int at_floor = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.1);
    Eigen::MatrixXd x(n, 1);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
      x(i, 0) = (i + 0.5) / n;
      y(i) = gpt_sin2pi(x(i, 0)) + noise(rng);
    }
    const auto known = GaussianProcess::fit(x, y, Eigen::VectorXd::Constant(n, 0.01));
    const auto unknown = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(n));
    at_floor += known.nugget_var() < 1e-5 ? 1 : 0;
    EXPECT_LT(known.nugget_var(), 0.2 * 0.01) << "seed " << seed;
    EXPECT_GT(unknown.nugget_var(), 0.01 / 1.5) << "seed " << seed;
    EXPECT_LT(unknown.nugget_var(), 0.01 * 1.5) << "seed " << seed;
    // The latent mean smooths the noisy data: near the truth (0.1 / sqrt(~10 points in a length) ~ 0.03).
    for (double xj : {0.2, 0.5, 0.8})
      EXPECT_NEAR(known.predict(Eigen::VectorXd::Constant(1, xj)).mean, gpt_sin2pi(xj), 0.12) << "seed " << seed;
  }
  EXPECT_GE(at_floor, 4);
}

// ARD (R&W Sec. 5.1): a function of x0 alone gives x1 a length far longer than x0's.
TEST(GaussianProcess, RecoversAnisotropicLengths) {
  const Eigen::MatrixXd x = gpt_design(25, 2, 3);
  Eigen::VectorXd y(25);
  for (int i = 0; i < 25; ++i) y(i) = gpt_sin2pi(x(i, 0));
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(25));
  EXPECT_GT(gp.lengths()(1), 5.0 * gp.lengths()(0));
  EXPECT_LT(gp.lengths()(0), 1.0);
}

// log_marginal_likelihood is R&W Eq. 2.30 computed directly, and the fit is a local maximum of it:
// moving any hyperparameter by 10 % (the mean held at its fitted value) does not increase it.
TEST(GaussianProcess, LikelihoodIsEq230AndTheFitMaximisesIt) {
  const Eigen::MatrixXd x = gpt_design(15, 2, 11);
  Eigen::VectorXd y(15), noise(15);
  for (int i = 0; i < 15; ++i) {
    y(i) = std::exp(-4.0 * (x.row(i).array() - 0.4).square().sum()) + 0.3 * x(i, 1);
    noise(i) = 1e-4 * (1 + i % 3);
  }
  const auto gp = GaussianProcess::fit(x, y, noise);
  const GpHyperparameters& h = gp.hyperparameters();
  const double nugget_floor = 1e-6 * (y.array() - y.mean()).square().sum() / 14.0;
  Eigen::MatrixXd k(15, 15);
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) k(i, j) = gpt_matern52(x.row(i).transpose(), x.row(j).transpose(), h);
  k.diagonal() += noise + Eigen::VectorXd::Constant(15, h.nugget_var + gp.jitter_var());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(k);
  const Eigen::VectorXd r = y.array() - h.mean;
  const double direct =
      -0.5 * r.dot(ldlt.solve(r)) - 0.5 * ldlt.vectorD().array().log().sum() - 7.5 * std::log(2.0 * std::numbers::pi);
  EXPECT_NEAR(gp.log_marginal_likelihood(), direct, 1e-8 * std::abs(direct) + 1e-8);
  for (int p = 0; p < 4; ++p) {
    for (double f : {0.9, 1.1}) {
      GpHyperparameters q = h;
      if (p < 2) q.lengths(p) = std::clamp(q.lengths(p) * f, 0.03, 5.0);
      if (p == 2) q.signal_var *= f;
      if (p == 3) {
        q.nugget_var *= f;
        if (q.nugget_var < nugget_floor) continue;  // at its bound: the maximum may lie beyond it
      }
      EXPECT_LE(GaussianProcess::condition(x, y, noise, q).log_marginal_likelihood(),
                gp.log_marginal_likelihood() + 1e-6)
          << "parameter " << p << " x " << f;
    }
  }
}

// R&W Eq. 5.12 against brute force: drop point i, condition the rest on the same hyperparameters,
// predict y_i (latent variance + its noise + the nugget).
TEST(GaussianProcess, LeaveOneOutMatchesBruteForce) {
  const Eigen::MatrixXd x = gpt_design(10, 2, 5);
  Eigen::VectorXd y(10), noise(10);
  for (int i = 0; i < 10; ++i) {
    y(i) = std::cos(3.0 * x(i, 0)) + x(i, 1) * x(i, 1);
    noise(i) = 1e-3 * (i % 4);
  }
  const auto gp = GaussianProcess::fit(x, y, noise);
  ASSERT_EQ(gp.jitter_var(), 0.0);
  const auto loo = gp.leave_one_out();
  for (int i = 0; i < 10; ++i) {
    Eigen::MatrixXd xs(9, 2);
    Eigen::VectorXd ys(9), ns(9);
    for (int j = 0, r = 0; j < 10; ++j) {
      if (j == i) continue;
      xs.row(r) = x.row(j);
      ys(r) = y(j);
      ns(r++) = noise(j);
    }
    const auto sub = GaussianProcess::condition(xs, ys, ns, gp.hyperparameters());
    const GpPoint p = sub.predict(x.row(i).transpose());
    EXPECT_NEAR(loo.mean(i), p.mean, 1e-8) << i;
    EXPECT_NEAR(loo.var(i), p.var + noise(i) + gp.nugget_var(), 1e-8) << i;
  }
}

// predict_joint's marginals are predict's (R&W Eq. 2.24 vs 2.25-2.26), and its covariance is symmetric.
TEST(GaussianProcess, JointDiagonalEqualsMarginals) {
  const Eigen::MatrixXd x = gpt_design(8, 2, 9);
  Eigen::VectorXd y = x.col(0).array().sin() + x.col(1).array();
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Constant(8, 1e-4));
  const Eigen::MatrixXd z = gpt_design(6, 2, 10);
  const auto [mean, cov] = gp.predict_joint(z);
  EXPECT_LT((cov - cov.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  for (int j = 0; j < 6; ++j) {
    const GpPoint p = gp.predict(z.row(j).transpose());
    EXPECT_NEAR(mean(j), p.mean, 1e-12);
    EXPECT_NEAR(cov(j, j), p.var, 1e-12);
  }
}

// One more observation at an observed point with small noise shrinks the variance there (R&W Eq. 2.26
// is monotone in the data) and keeps the hyperparameters.
TEST(GaussianProcess, ObservationShrinksVariance) {
  Eigen::MatrixXd x(5, 1);
  x << 0.1, 0.3, 0.5, 0.7, 0.9;
  const Eigen::VectorXd y = x.col(0).array().square();
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Constant(5, 0.01));
  const Eigen::VectorXd at = x.row(2).transpose();
  const auto more = gp.with_observation(at, y(2), 1e-4);
  EXPECT_LT(more.predict(at).var, 0.5 * gp.predict(at).var);
  EXPECT_EQ(more.size(), 6);
  EXPECT_EQ(more.lengths(), gp.lengths());
  EXPECT_EQ(more.signal_var(), gp.signal_var());
}

TEST(GaussianProcess, BadInputsThrow) {
  const Eigen::MatrixXd x = gpt_design(4, 2, 1);
  const Eigen::VectorXd y = Eigen::VectorXd::Ones(4), noise = Eigen::VectorXd::Zero(4);
  EXPECT_THROW((void)GaussianProcess::fit(x, Eigen::VectorXd::Ones(3), noise), std::invalid_argument);
  EXPECT_THROW((void)GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_THROW((void)GaussianProcess::fit(x.topRows(1), y.head(1), noise.head(1)), std::invalid_argument);
  Eigen::VectorXd y_nan = y;
  y_nan(2) = std::nan("");
  EXPECT_THROW((void)GaussianProcess::fit(x, y_nan, noise), std::invalid_argument);
  Eigen::VectorXd negative = noise;
  negative(1) = -1e-3;
  EXPECT_THROW((void)GaussianProcess::fit(x, y, negative), std::invalid_argument);
  const auto gp = GaussianProcess::fit(x, y, noise);
  EXPECT_THROW((void)gp.predict(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW((void)gp.with_observation(Eigen::VectorXd::Zero(1), 0.0, 0.0), std::invalid_argument);
  // A constant y fits (standardization falls back to unit scale) and predicts the constant.
  EXPECT_NEAR(gp.predict(Eigen::VectorXd::Constant(2, 0.5)).mean, 1.0, 1e-6);
}

}  // namespace
}  // namespace rigtwin::twin
