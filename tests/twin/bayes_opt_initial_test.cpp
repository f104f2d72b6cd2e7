// The initial design's size (twin/bayes_opt.hpp recommended_initial_design) on a DEM response: the
// truth is the twin's own 52-point grid of issue 15 (docs/optimize_grid.json: 13 frequencies x 4
// amplitudes of the small steel lab, 0.5 s of vibration, two replicas per point), smoothed by the
// GP fitted to it — a ridge of nearly equal density along Gamma ~ 0.4-0.5 with a maximum near
// (0.30 mm, 20 Hz). The optimiser sees that truth through Gaussian noise of the grid runs' own
// size (sd 0.002 at 5 Hz to 0.006 at 35 Hz), budget 17 (a third of the grid), batch 2, as
// `rigtwin optimize` runs by default. Measured over 30 seeds: 5 initial runs (the old default)
// within one grid step (2.5 Hz, 0.1 mm) of the truth's best for 19, 6 for 26, 7 (the rule) for 28,
// 8 for 27; with the surface roughened (lengths x 0.6, no nugget) 17, 21, 24, 26. Asserted: the
// rule's 7 for at least 22 of 30 and at least 3 more than 5 initial runs. No DEM; ~3 s.
#include "rigtwin/twin/bayes_opt.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>

#ifndef RIGTWIN_SOURCE_DIR
#error "RIGTWIN_SOURCE_DIR must name the source tree (tests/twin/CMakeLists.txt)"
#endif

namespace rigtwin::twin {
namespace {

constexpr double cInitALo_mm = 0.1, cInitASpan_mm = 0.3, cInitFLo_hz = 5.0, cInitFSpan_hz = 30.0;

GaussianProcess grid_truth() {
  const std::string path = std::string(RIGTWIN_SOURCE_DIR) + "/docs/optimize_grid.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const nlohmann::json d = nlohmann::json::parse(in);
  const auto& g = d.at("grid");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(g.size()), 2);
  Eigen::VectorXd y(x.rows()), noise(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const auto& p = g[static_cast<std::size_t>(i)];
    x(i, 0) = (p.at("amplitude_mm").get<double>() - cInitALo_mm) / cInitASpan_mm;
    x(i, 1) = (p.at("frequency_hz").get<double>() - cInitFLo_hz) / cInitFSpan_hz;
    y(i) = p.at("value").get<double>();
    noise(i) = std::pow(p.at("u_random").get<double>(), 2);
  }
  return GaussianProcess::fit(x, y, noise);
}

/// Seeds (of 30) whose optimum lies within one grid step of the truth's maximum.
int hits_with_initial(const GaussianProcess& truth, const SurrogateMaximum& best, int initial) {
  int hits = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    std::mt19937_64 rng(seed * 977);
    std::normal_distribution<double> normal(0.0, 1.0);
    const BatchEvaluator evaluate = [&](const Eigen::MatrixXd& unit) {
      std::vector<Evaluation> out;
      for (Eigen::Index r = 0; r < unit.rows(); ++r) {
        const double sd = 0.002 + 0.004 * unit(r, 1);
        out.push_back({truth.predict(unit.row(r).transpose()).mean + sd * normal(rng), sd});
      }
      return out;
    };
    BayesOptOptions o;
    o.budget = 17;
    o.batch = 2;
    o.initial = initial;
    o.seed = seed;
    const BayesOptResult r = maximize(evaluate, 2, o);
    const double da_mm = (r.optimum.x(0) - best.x(0)) * cInitASpan_mm;
    const double df_hz = (r.optimum.x(1) - best.x(1)) * cInitFSpan_hz;
    hits += std::abs(da_mm) <= 0.1 && std::abs(df_hz) <= 2.5 ? 1 : 0;
  }
  return hits;
}

TEST(InitialDesign, TheRuleIsFortyPercentBetweenTwoDPlusTwoAndTenD) {
  EXPECT_EQ(recommended_initial_design(17, 2), 7);
  EXPECT_EQ(recommended_initial_design(10, 2), 6);   // 2 d + 2 floor
  EXPECT_EQ(recommended_initial_design(4, 2), 6);    // more than a budget of 4: the caller refuses it
  EXPECT_EQ(recommended_initial_design(100, 2), 20);  // 10 d cap
  EXPECT_EQ(recommended_initial_design(30, 3), 12);
  EXPECT_THROW((void)recommended_initial_design(0, 2), std::invalid_argument);
  EXPECT_THROW((void)recommended_initial_design(10, 0), std::invalid_argument);
}

TEST(InitialDesign, TheRecommendedSizeFindsTheDemGridsBestMoreOftenThanFiveRuns) {
  const GaussianProcess truth = grid_truth();
  const SurrogateMaximum best = posterior_mean_maximum(truth);
  const int rule = hits_with_initial(truth, best, recommended_initial_design(17, 2));
  const int five = hits_with_initial(truth, best, 5);
  EXPECT_GE(rule, 22) << "of 30 seeds; 5 initial runs: " << five;
  EXPECT_GE(rule, five + 3) << "of 30 seeds";
}

}  // namespace
}  // namespace rigtwin::twin
