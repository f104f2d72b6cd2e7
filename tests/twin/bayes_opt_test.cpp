// Bayesian optimisation (twin/bayes_opt.hpp) on analytic surfaces with known maxima: expected
// improvement's closed form (Jones, Schonlau & Welch 1998 Eq. 15), the kriging-believer batches
// (Ginsbourger et al. 2010), determinism, the budget and resuming. No database, no DEM.
#include "rigtwin/twin/bayes_opt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace rigtwin::twin {
namespace {

/// A broad Gaussian bump, maximum 1 at (0.62, 0.37), width 0.25: the smooth case.
double bot_bump(const Eigen::VectorXd& x) {
  return std::exp(-((x(0) - 0.62) * (x(0) - 0.62) + (x(1) - 0.37) * (x(1) - 0.37)) / (2.0 * 0.25 * 0.25));
}

/// A broad low hill (0.5 at (0.45, 0.5), width 0.3) plus a narrow peak (width 0.06, centred 0.05
/// from the x0 = 1 edge at (0.95, 0.3)); the global maximum is 1.10 at ~(0.948, 0.301).
double bot_narrow(const Eigen::VectorXd& x) {
  const double hill =
      0.5 * std::exp(-((x(0) - 0.45) * (x(0) - 0.45) + (x(1) - 0.5) * (x(1) - 0.5)) / (2.0 * 0.3 * 0.3));
  const double peak = std::exp(-((x(0) - 0.95) * (x(0) - 0.95) + (x(1) - 0.3) * (x(1) - 0.3)) / (2.0 * 0.06 * 0.06));
  return hill + peak;
}

/// An evaluator of f with Gaussian noise of sd u (its own seeded stream) that counts its calls.
struct BotEvaluator {
  explicit BotEvaluator(double (*inF)(const Eigen::VectorXd&), double inU = 0.0, std::uint64_t inSeed = 12345)
      : f(inF), u(inU), rng(inSeed) {}
  double (*f)(const Eigen::VectorXd&);
  double u;
  std::mt19937_64 rng;
  std::vector<int> calls;  // rows per call
  std::vector<Evaluation> operator()(const Eigen::MatrixXd& p) {
    calls.push_back(static_cast<int>(p.rows()));
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<Evaluation> out;
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      EXPECT_TRUE((p.row(i).array() >= 0.0).all() && (p.row(i).array() <= 1.0).all());
      out.push_back({f(p.row(i).transpose()) + (u > 0.0 ? u * normal(rng) : 0.0), u});
    }
    return out;
  }
};

BayesOptResult bot_run(BotEvaluator& ev, const BayesOptOptions& options) {
  return maximize([&](const Eigen::MatrixXd& p) { return ev(p); }, 2, options);
}

TEST(ExpectedImprovement, ClosedForm) {
  EXPECT_DOUBLE_EQ(expected_improvement(1.5, 0.0, 1.0), 0.5);  // sd = 0: the improvement itself
  EXPECT_DOUBLE_EQ(expected_improvement(0.5, 0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(expected_improvement(0.5, -1.0, 1.0), 0.0);
  EXPECT_NEAR(expected_improvement(2.0, 1.0, 2.0), 0.3989422804014327, 1e-15);  // sd phi(0)
  EXPECT_NEAR(expected_improvement(2.0, 3.0, 2.0), 3.0 * 0.3989422804014327, 1e-14);
  EXPECT_NEAR(expected_improvement(3.0, 1.0, 2.0), 0.8413447460685429 + 0.2419707245191434, 1e-14);   // z = 1
  EXPECT_NEAR(expected_improvement(1.0, 1.0, 2.0), -0.1586552539314571 + 0.2419707245191434, 1e-14);  // z = -1
  EXPECT_GT(expected_improvement(-8.0, 1.0, 0.0), 0.0);  // far below: tiny but positive
  EXPECT_LT(expected_improvement(-8.0, 1.0, 0.0), 1e-15);
}

TEST(LatinHypercube, EachColumnHitsEveryStratumOnce) {
  const Eigen::MatrixXd x = latin_hypercube(9, 3, 4);
  for (int k = 0; k < 3; ++k) {
    std::vector<int> hits(9, 0);
    for (int i = 0; i < 9; ++i) ++hits[static_cast<std::size_t>(std::floor(x(i, k) * 9))];
    for (int h : hits) EXPECT_EQ(h, 1);
  }
  EXPECT_EQ(latin_hypercube(9, 3, 4), x);
  EXPECT_THROW((void)latin_hypercube(0, 2, 1), std::invalid_argument);
}

// A kriging-believer batch: distinct points, apart from the data, inside the box.
TEST(ProposeBatch, PointsAreDistinctAndInTheBox) {
  const Eigen::MatrixXd x = latin_hypercube(6, 2, 2);
  Eigen::VectorXd y(6);
  for (int i = 0; i < 6; ++i) y(i) = bot_bump(x.row(i).transpose());
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(6));
  const Eigen::MatrixXd p = propose_batch(gp, 5);
  ASSERT_EQ(p.rows(), 5);
  EXPECT_TRUE((p.array() >= 0.0).all() && (p.array() <= 1.0).all());
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < i; ++j) EXPECT_GT((p.row(i) - p.row(j)).norm(), 1e-6);
    for (int j = 0; j < 6; ++j) EXPECT_GT((p.row(i) - x.row(j)).norm(), 1e-6);
  }
}

// The smooth bump with budget 17 (6 LHS + 11 EI points), batch 1 and 2, seeds 1..3: the optimum
// of the final GP within 0.05 of (0.62, 0.37), and the box has little chance of hiding better.
TEST(Maximize, FindsTheSmoothBump) {
  const Eigen::Vector2d truth(0.62, 0.37);
  for (int batch : {1, 2}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      BotEvaluator ev{bot_bump};
      BayesOptOptions options;
      options.budget = 17;
      options.batch = batch;
      options.seed = seed;
      const auto r = bot_run(ev, options);
      EXPECT_EQ(r.y.size(), 17);
      EXPECT_LT((r.optimum.x - truth).norm(), 0.05) << "batch " << batch << " seed " << seed;
      EXPECT_NEAR(r.optimum.mean, 1.0, 0.02) << "batch " << batch << " seed " << seed;
      EXPECT_LT(r.probability_better_elsewhere, 0.2) << "batch " << batch << " seed " << seed;
    }
  }
}

// u = 0.02 on a surface of range 1 (the u given to the GP as known noise): still within 0.1.
TEST(Maximize, FindsTheBumpThroughNoise) {
  const Eigen::Vector2d truth(0.62, 0.37);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    BotEvaluator ev{bot_bump, 0.02, seed + 100};
    BayesOptOptions options;
    options.budget = 17;
    options.seed = seed;
    const auto r = bot_run(ev, options);
    EXPECT_LT((r.optimum.x - truth).norm(), 0.1) << "seed " << seed;
    EXPECT_NEAR(r.optimum.mean, 1.0, 0.05) << "seed " << seed;
  }
}

// The narrow peak: budget 40 (6 LHS + 34), batch 1. EI alone (explore_every = 0) refines the peak
// only if the 6-point initial design happens to land in its basin: the GP fitted to the hill alone
// is confidently smooth (lengths ~0.7), EI is ~0 near the edge, and probability_better_elsewhere
// is fooled as well (< 0.01). Measured over seeds 1..10 at budget 40: EI alone found it for seeds
// 1, 7, 8 (3/10; seeds 1..5 at budgets 30 and 60: seed 1 only); with a pure-exploration round every
// 3rd round (explore_every = 3) for seeds 1, 2, 4, 5, 7, 8 (6/10; at budget 30: 4/10). This test
// runs the exploring variant on seeds 1..5 (measured: found for 1, 2, 4, 5, within 0.01) and asserts
// what that rate supports -- at least 3 of 5 found -- and that every seed's answer is at one of the
// two local maxima, never elsewhere.
TEST(Maximize, NarrowPeakNearTheEdge) {
  const Eigen::Vector2d peak(0.948, 0.301), hill(0.45, 0.5);
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    BotEvaluator ev{bot_narrow};
    BayesOptOptions options;
    options.budget = 40;
    options.seed = seed;
    options.explore_every = 3;
    const auto r = bot_run(ev, options);
    const double to_peak = (r.optimum.x - peak).norm(), to_hill = (r.optimum.x - hill).norm();
    EXPECT_TRUE(to_peak < 0.05 || to_hill < 0.05) << "seed " << seed;
    found += to_peak < 0.05 ? 1 : 0;
  }
  EXPECT_GE(found, 3);
}

// P(better elsewhere) is large for a GP on 3 points: most of the box is unknown.
TEST(ProbabilityBetterElsewhere, LargeForThreePoints) {
  Eigen::MatrixXd x(3, 2);
  x << 0.2, 0.3, 0.5, 0.8, 0.9, 0.4;
  Eigen::VectorXd y(3);
  for (int i = 0; i < 3; ++i) y(i) = bot_bump(x.row(i).transpose());
  const auto gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(3));
  const auto best = posterior_mean_maximum(gp);
  EXPECT_GT(probability_better_elsewhere(gp, best.x), 0.5);
  EXPECT_EQ(probability_better_elsewhere(gp, best.x, 64, 500, 9), probability_better_elsewhere(gp, best.x, 64, 500, 9));
}

TEST(Maximize, SameSeedSameResultBitForBit) {
  BotEvaluator ev1{bot_bump, 0.02}, ev2{bot_bump, 0.02};
  BayesOptOptions options;
  options.budget = 12;
  options.batch = 2;
  options.seed = 5;
  const auto a = bot_run(ev1, options), b = bot_run(ev2, options);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.optimum.x, b.optimum.x);
  EXPECT_EQ(a.probability_better_elsewhere, b.probability_better_elsewhere);
  options.seed = 6;
  BotEvaluator ev3{bot_bump, 0.02};
  EXPECT_NE(bot_run(ev3, options).x, a.x);
}

// Budget 17, batch 4, 6 initial: calls of 6, 4, 4, 3 rows; 17 evaluations exactly.
TEST(Maximize, BatchRespectsTheBudget) {
  BotEvaluator ev{bot_bump};
  BayesOptOptions options;
  options.budget = 17;
  options.batch = 4;
  const auto r = bot_run(ev, options);
  EXPECT_EQ(ev.calls, (std::vector<int>{6, 4, 4, 3}));
  EXPECT_EQ(r.x.rows(), 17);
  EXPECT_EQ(r.rounds, 4);
}

// Resuming from the first k stored evaluations (at a round boundary, or inside the initial
// design) evaluates only the rest, and repeats the original run bit for bit.
TEST(Maximize, ResumesFromPriorPoints) {
  BotEvaluator ev{bot_bump};
  BayesOptOptions options;
  options.budget = 14;
  options.batch = 2;
  options.seed = 3;
  const auto full = bot_run(ev, options);
  for (int k : {10, 3}) {  // 10 = 6 initial + 2 rounds of 2
    BayesOptOptions resumed = options;
    resumed.prior_x = full.x.topRows(k);
    resumed.prior_y = full.y.head(k);
    resumed.prior_u = full.u.head(k);
    BotEvaluator ev2{bot_bump};
    const auto r = bot_run(ev2, resumed);
    int evaluated = 0;
    for (int c : ev2.calls) evaluated += c;
    EXPECT_EQ(evaluated, 14 - k) << "k " << k;
    EXPECT_EQ(r.x, full.x) << "k " << k;
    EXPECT_EQ(r.optimum.x, full.optimum.x) << "k " << k;
  }
  // Prior points at or beyond the budget: nothing is evaluated.
  BayesOptOptions done = options;
  done.prior_x = full.x;
  done.prior_y = full.y;
  done.prior_u = full.u;
  BotEvaluator ev3{bot_bump};
  EXPECT_EQ(bot_run(ev3, done).x, full.x);
  EXPECT_TRUE(ev3.calls.empty());
}

TEST(Maximize, BadOptionsThrow) {
  BotEvaluator ev{bot_bump};
  BayesOptOptions options;
  options.budget = 5;
  options.initial = 6;
  EXPECT_THROW((void)bot_run(ev, options), std::invalid_argument);
  options.initial = 0;
  options.batch = 0;
  EXPECT_THROW((void)bot_run(ev, options), std::invalid_argument);
  options.batch = 1;
  EXPECT_THROW((void)maximize([&](const Eigen::MatrixXd& p) { return ev(p); }, 0, options), std::invalid_argument);
  options.prior_x = Eigen::MatrixXd::Zero(2, 3);  // wrong dimension
  options.prior_y = options.prior_u = Eigen::VectorXd::Zero(2);
  EXPECT_THROW((void)bot_run(ev, options), std::invalid_argument);
  BayesOptOptions short_answer;
  EXPECT_THROW((void)maximize([](const Eigen::MatrixXd&) { return std::vector<Evaluation>(1); }, 2, short_answer),
               std::runtime_error);
}

}  // namespace
}  // namespace rigtwin::twin
