// The live twin's model (twin/calibrated_surrogate.hpp): a calibration's surrogate rebuilt from
// what calibrate() returns (and stores) predicts the stand-in's known density law
// (calibration_stand_in.hpp) at vibrations between the calibrated experiments within its u, says
// when a vibration lies outside what was calibrated (and is less sure there), reproduces
// calibrate()'s own fit at the experiments, and refuses a design that does not hang together.
#include "rigtwin/twin/calibrated_surrogate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "calibration_stand_in.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::twin {
namespace {

CalibrationDesign design_of(const CalibrationResult& r, const StandIn& s, std::uint64_t seed) {
  CalibrationDesign d;
  d.params = s.params;
  d.targets = s.targets;
  d.thetas = r.thetas;
  d.predictions = r.predictions;
  for (const ParameterPosterior& p : r.parameters) {
    d.posterior_mean.push_back(p.mean);
    d.posterior_sd.push_back(p.sd);
  }
  d.correlation = r.correlation;
  d.seed = seed;
  return d;
}

/// {A_mm, f_hz} at 20 Hz for a Gamma (Eq. 17 inverted), as the stand-in's experiments.
std::vector<double> at_gamma(double gamma, double f_hz = 20.0) {
  return {gamma * 9.80665 / std::pow(2.0 * std::numbers::pi * f_hz, 2) * 1e3, f_hz};
}

struct Calibrated {
  StandIn s = make_stand_in(2, 4, 21);
  CalibrationResult r;
  CalibrationDesign d;
  Calibrated() {
    CalibrationOptions o;
    o.budget_runs = 4 * 9;
    o.seed = 5;
    o.mcmc_steps = 4000;
    r = calibrate(s.params, s.targets, s.evaluator(), o);
    d = design_of(r, s, o.seed);
  }
};

const Calibrated& calibrated() {
  static const Calibrated c;  // one calibration (36 stand-in runs, ~1 s) for the tests below
  return c;
}

TEST(CalibratedSurrogate, PredictsAVibrationBetweenTheExperimentsWithinItsUncertainty) {
  const Calibrated& c = calibrated();
  const CalibratedSurrogate sur(c.d);
  const double e_true = c.s.truth[1];
  for (const double gamma : {0.45, 1.0, 2.2}) {  // the experiments are at Gamma 0.3, 0.65, 1.4, 3
    const CalibratedPrediction p = sur.predict(at_gamma(gamma));
    const double truth = law_density(c.s.truth[0], e_true, gamma);
    EXPECT_FALSE(p.extrapolated) << gamma << ": " << p.note;
    EXPECT_GT(p.u, 0.0);
    EXPECT_NEAR(p.value, truth, 3.0 * p.u) << "Gamma " << gamma;
    // Every part is there, and they add in quadrature.
    EXPECT_GT(p.u_parameters, 0.0);
    EXPECT_GT(p.u_twin, 0.0);
    EXPECT_NEAR(p.u * p.u, p.u_parameters * p.u_parameters + p.u_surrogate * p.u_surrogate + p.u_bed * p.u_bed +
                              p.u_twin * p.u_twin, 1e-15);
    // Informative: far tighter than the prior's spread of the law over friction (~0.04).
    EXPECT_LT(p.u, 0.015) << "Gamma " << gamma;
  }
  // The same answer twice: the draws are seeded (a live display must not flicker by chance).
  EXPECT_EQ(sur.predict(at_gamma(1.0)).value, sur.predict(at_gamma(1.0)).value);
}

TEST(CalibratedSurrogate, AtTheExperimentsItAgreesWithCalibratesOwnFit) {
  const Calibrated& c = calibrated();
  const CalibratedSurrogate sur(c.d);
  const auto at = sur.at_targets();
  ASSERT_EQ(at.size(), c.r.targets.size());
  for (std::size_t j = 0; j < at.size(); ++j) {
    // calibrate() reports mu at the posterior mean; here it is the mean over the posterior: they
    // differ by the law's curvature over the posterior's width, well inside the parameters' u.
    EXPECT_NEAR(at[j].value, c.r.targets[j].calibrated, 1e-3 + at[j].u_parameters) << j;
    EXPECT_GE(at[j].u, c.r.targets[j].calibrated_u - 1e-9) << j;  // the parameters' part is added
  }
}

TEST(CalibratedSurrogate, SaysWhenAVibrationIsOutsideWhatWasCalibrated) {
  const Calibrated& c = calibrated();
  const CalibratedSurrogate sur(c.d);
  ASSERT_EQ(sur.condition_lo().size(), 2U);
  // Every experiment ran at 20 Hz: 30 Hz was never calibrated (frequency is no input then).
  const CalibratedPrediction other_f = sur.predict(at_gamma(1.0, 30.0));
  EXPECT_TRUE(other_f.extrapolated);
  EXPECT_NE(other_f.note.find("condition 1"), std::string::npos) << other_f.note;
  // An amplitude beyond the largest experiment's: flagged, and less sure than inside.
  const CalibratedPrediction beyond = sur.predict(at_gamma(12.0));
  EXPECT_TRUE(beyond.extrapolated);
  EXPECT_NE(beyond.note.find("condition 0"), std::string::npos) << beyond.note;
  EXPECT_GT(beyond.u_surrogate, sur.predict(at_gamma(1.0)).u_surrogate);
  EXPECT_THROW((void)sur.predict({1.0}), InputError);
  EXPECT_THROW((void)sur.predict({std::nan(""), 20.0}), InputError);
}

TEST(CalibratedSurrogate, RefusesADesignThatDoesNotHangTogether) {
  const Calibrated& c = calibrated();
  CalibrationDesign d = c.d;
  d.thetas.pop_back();  // one point fewer than rows of predictions
  EXPECT_THROW(CalibratedSurrogate{d}, InputError);
  d = c.d;
  d.posterior_sd.pop_back();
  EXPECT_THROW(CalibratedSurrogate{d}, InputError);
  d = c.d;
  d.predictions[0].pop_back();
  EXPECT_THROW(CalibratedSurrogate{d}, InputError);
  d = c.d;
  d.params.clear();
  EXPECT_THROW(CalibratedSurrogate{d}, InputError);
}

}  // namespace
}  // namespace rigtwin::twin
