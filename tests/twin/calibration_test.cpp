// The calibration algorithm (twin/calibration.hpp) on a stand-in for the twin whose truth is
// known: a smooth density law rho(mu, e; Gamma) with the shape of the paper's Fig. 7 (denser with
// Gamma towards a plateau, looser with friction, the restitution mattering more at high Gamma),
// each "run" with its own u and noise, and synthetic experiments made by the same law at
// parameter values drawn at random inside the test (seeded). Identifiability in the sense of
// Kennedy & O'Hagan (2001): the 95 % interval covers the truth (at least 4 of 5 draws: the
// nominal rate, 0.95^5 = 0.77 for all five, would make "all" a 23 % false alarm), and it narrows
// as experiments are added. Bad inputs are refused before any run. The same algorithm on the
// real twin: calibration_twin_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/calibration.hpp"
#include "calibration_stand_in.hpp"

namespace rigtwin::twin {
namespace {

bool covers(const ParameterPosterior& p, double v) { return v >= p.ci95[0] && v <= p.ci95[1]; }

TEST(Calibration, TheNinetyFivePercentIntervalCoversTheTruthOverSeveralDraws) {
  int covered = 0, cases = 0;
  for (std::uint64_t draw = 1; draw <= 5; ++draw) {
    StandIn s = make_stand_in(2, 5, 100 + draw);
    CalibrationOptions o;
    o.budget_runs = 5 * 14;  // 6 initial points + 8 sequential, x 5 experiments
    o.batch = 2;
    o.seed = draw;
    o.mcmc_steps = 6000;  // 4 chains x 3000 kept steps: the intervals' percentiles to ~0.01 of the box
    const CalibrationResult r = calibrate(s.params, s.targets, s.evaluator(), o);
    ASSERT_EQ(r.parameters.size(), 2U);
    EXPECT_EQ(r.thetas.size(), 14U);
    bool all = true;
    for (std::size_t i = 0; i < 2; ++i) all = all && covers(r.parameters[i], s.truth[i]);
    covered += all ? 1 : 0;
    ++cases;
    EXPECT_LT(r.mcmc_rhat, 1.1) << "draw " << draw;
    // The residuals of the fitted experiments are those of a fit, not of a miss.
    for (const TargetFit& f : r.targets) EXPECT_LT(std::abs(f.residual_z), 3.5) << "draw " << draw;
    // The surrogate against held-out runs: within its own 2 sd for most runs.
    EXPECT_GE(r.surrogate.fraction_within_2sd, 0.8) << "draw " << draw;
    // Friction is identified (its interval well inside the prior), as the law's slope makes it.
    EXPECT_LT(r.parameters[0].ci95[1] - r.parameters[0].ci95[0], 0.5 * (s.params[0].hi - s.params[0].lo));
  }
  EXPECT_GE(covered, 4) << covered << " of " << cases << " draws covered both parameters";
}

TEST(Calibration, TheIntervalNarrowsAsExperimentsAreAdded) {
  // One parameter (friction); 1, then 3, then 6 experiments over Gamma 0.3..3, same truth.
  std::vector<double> widths;
  for (const int k : {1, 3, 6}) {
    StandIn s = make_stand_in(1, k, 42);
    CalibrationOptions o;
    o.budget_runs = 8 * k;
    o.seed = 3;
    const CalibrationResult r = calibrate(s.params, s.targets, s.evaluator(), o);
    EXPECT_TRUE(covers(r.parameters[0], s.truth[0])) << k << " experiments";
    widths.push_back(r.parameters[0].ci95[1] - r.parameters[0].ci95[0]);
  }
  EXPECT_LT(widths[1], widths[0]);
  EXPECT_LT(widths[2], widths[1]);
}

TEST(Calibration, AKilledCalibrationRunAgainAsksForTheSamePoints) {
  // The design is a function of the seed and the results, so a rerun meets every stored run
  // again (the CLI's resumption: each point's runs found by their content hash).
  StandIn a = make_stand_in(2, 3, 7), b = make_stand_in(2, 3, 7);
  CalibrationOptions o;
  o.budget_runs = 3 * 9;
  o.seed = 11;
  const CalibrationResult ra = calibrate(a.params, a.targets, a.evaluator(), o);
  const CalibrationResult rb = calibrate(b.params, b.targets, b.evaluator(), o);
  ASSERT_EQ(ra.thetas.size(), rb.thetas.size());
  for (std::size_t i = 0; i < ra.thetas.size(); ++i) EXPECT_EQ(ra.thetas[i], rb.thetas[i]) << "point " << i;
  EXPECT_EQ(ra.parameters[0].mean, rb.parameters[0].mean);
}

TEST(Calibration, BadInputsAreRefusedBeforeAnyRun) {
  StandIn s = make_stand_in(2, 1, 5);
  CalibrationOptions o;
  o.budget_runs = 100;
  auto where = [&](const std::vector<CalibratedParameter>& ps, const std::vector<CalibrationTarget>& ts,
                   const CalibrationOptions& opt) -> std::string {
    try {
      (void)calibrate(ps, ts, s.evaluator(), opt);
    } catch (const InputError& e) {
      return e.where() + ": " + e.what();
    }
    return "(no error)";
  };
  // Two parameters, one experiment: says how many are needed.
  EXPECT_NE(where(s.params, s.targets, o).find("--experiments"), std::string::npos);
  EXPECT_NE(where(s.params, s.targets, o).find("at least 2 experiments"), std::string::npos);
  StandIn t = make_stand_in(2, 3, 5);
  o.budget_runs = 10;  // the initial design needs 6 x 3
  EXPECT_NE(where(t.params, t.targets, o).find("needs 18 runs"), std::string::npos);
  o.budget_runs = 100;
  auto bad = t.params;
  bad[0].lo = -0.1;  // negative friction
  EXPECT_NE(where(bad, t.targets, o).find("--prior"), std::string::npos);
  bad = t.params;
  bad[1].hi = 1.2;  // restitution above 1
  EXPECT_NE(where(bad, t.targets, o).find("--prior"), std::string::npos);
  EXPECT_NE(where({}, t.targets, o).find("--params"), std::string::npos);
  EXPECT_EQ(s.calls + t.calls, 0);
  EXPECT_THROW((void)default_prior("stickiness", "--params"), InputError);
}

}  // namespace
}  // namespace rigtwin::twin
