// Issue 15 "Identifiability" on the twin itself: synthetic experiments whose Eq. 8 density after
// vibration is the twin's own prediction at a friction drawn at random inside the test (seeded),
// then `calibrate` (twin/calibration.hpp) with the twin as its model, the way `rigtwin calibrate`
// runs it (twin_experiments: each design point's beds settled with its friction, its runs, its
// predictions). Five draws: the 95 % interval covers the drawn friction in at least 4; and for one
// draw the interval narrows from one experiment to three. The twin here is the small lab's (275 particles,
// 8 cycles, one replica, predictions at 0.5 s, inside the simulated span); the model is the twin
// with the truth's own systematic errors (size error, container model), so only the run-to-run
// part of each prediction's u (u_random) enters: the synthetic truth shares the rest exactly.
// Labelled long (a few minutes on 2 cores).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "rigtwin/twin/calibration.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "twin_lab.hpp"

namespace rigtwin::test {
namespace {

constexpr double cSynthDuration_s = 0.5;

/// Three vibrations of the top table on z, Gamma 0.27 to 1.5 (0.3 mm at 15, 25, 35 Hz).
constexpr std::array<double, 3> cSynthFrequencies_hz = {15.0, 25.0, 35.0};

twin::TwinOptions synth_options() {
  twin::TwinOptions o = predict_options();
  return o;
}

/// An experiment of the lab's powder with the lab's bed before and `after_density` after (Eq. 8
/// inverted for the height), its sensor run a 0.3 mm sine at f on top.z.
std::int64_t add_synthetic_experiment(db::Connection& conn, double f_hz, double after_density) {
  db::ExperimentInput in;
  in.powder = "steel300";
  in.container = "c30";
  in.powder_mass_kg = cLabMass_kg;
  in.inverter_frequency_hz = {0.0, 0.0, f_hz};
  in.eccentric_setting = {0.0, 0.0, 40.0};
  in.vibration_duration_s = cSynthDuration_s;
  const double area = std::numbers::pi * cLabContainer_m * cLabContainer_m / 4.0;
  const double h_after = cLabMass_kg / (cLabDensity_kg_m3 * area * after_density);
  for (int i = 0; i < 10; ++i) {
    in.heights_before_m.push_back(cLabFill_m * (1.0 + 0.001 * i));
    in.heights_after_m.push_back(h_after * (1.0 + 0.0005 * (i - 4.5)));
  }
  const std::int64_t id = db::add_experiment(conn, in);
  (void)write_sine_run(conn, id, {{"top.x", 0.0, 0.0, 0.0, 2e-6}, {"top.z", 0.3e-3, f_hz, 0.0, 2e-6}});
  return id;
}

/// The twin as the calibration's model: every theta run for every target in one batch.
twin::CalibrationEvaluator twin_evaluator(SettledLab& lab, const std::vector<twin::CalibratedParameter>& params,
                                          const std::vector<twin::CalibrationTarget>& targets) {
  return [&lab, params, targets](const std::vector<std::vector<double>>& thetas) {
    std::vector<twin::ExperimentTwinJob> jobs;
    for (const auto& th : thetas) {
      twin::TwinOptions o = synth_options();
      o.contact = twin::contact_of(params, th);
      for (const auto& t : targets) jobs.push_back({t.experiment_id, o});
    }
    twin::PredictionRequest req;
    req.jobs = 2;
    req.fallback_to_last_reading = true;
    const auto twins = twin::twin_experiments(lab.conn(), lab.context(), jobs, req);
    std::vector<std::vector<twin::TargetPrediction>> out;
    std::size_t k = 0;
    for (std::size_t i = 0; i < thetas.size(); ++i) {
      std::vector<twin::TargetPrediction> row;
      for (std::size_t j = 0; j < targets.size(); ++j, ++k) {
        double v = 0.0, u = 0.0;
        if (twins[k].fallback) {
          v = twins[k].fallback->value;
          u = twins[k].fallback->u;
        } else {
          const auto& p = twins[k].prediction.record;
          v = p.value;
          u = std::hypot(p.u_replicas, p.u_extrapolation);
        }
        row.push_back({v, u, 0, u});
      }
      out.push_back(row);
    }
    return out;
  };
}

struct SynthResult {
  double truth = 0.0;
  twin::ParameterPosterior posterior;
};

SynthResult calibrate_synthetic(std::uint64_t draw, int experiments) {
  SettledLab lab;
  std::mt19937_64 rng(draw);
  const double truth = std::uniform_real_distribution<double>(0.1, 0.7)(rng);
  const std::vector<twin::CalibratedParameter> params = {twin::default_prior("friction", "test")};
  // The truth's predictions: the twin at the drawn friction for each vibration.
  std::vector<std::int64_t> templates;
  for (int j = 0; j < experiments; ++j) {
    templates.push_back(add_synthetic_experiment(lab.conn(), cSynthFrequencies_hz[static_cast<std::size_t>(j)], 0.55));
  }
  std::vector<twin::ExperimentTwinJob> truth_jobs;
  twin::TwinOptions o = synth_options();
  o.contact.friction = truth;
  for (const std::int64_t id : templates) truth_jobs.push_back({id, o});
  twin::PredictionRequest req;
  req.jobs = 2;
  req.fallback_to_last_reading = true;
  const auto truths = twin::twin_experiments(lab.conn(), lab.context(), truth_jobs, req);
  std::vector<twin::CalibrationTarget> targets;
  for (int j = 0; j < experiments; ++j) {
    const auto& t = truths[static_cast<std::size_t>(j)];
    const double v = t.fallback ? t.fallback->value : t.prediction.record.value;
    const std::int64_t id = add_synthetic_experiment(lab.conn(), cSynthFrequencies_hz[static_cast<std::size_t>(j)], v);
    const db::Experiment e = db::get_experiment(lab.conn(), id);
    const auto& after = e.phases.back().density;
    targets.push_back({id, after.packing_density, after.standard_uncertainty,
                       {0.3, cSynthFrequencies_hz[static_cast<std::size_t>(j)]}});
  }
  twin::CalibrationOptions co;
  co.budget_runs = 8 * experiments;  // 4 initial points + 4 sequential
  co.batch = 2;
  co.seed = draw;
  const twin::CalibrationResult r = twin::calibrate(params, targets, twin_evaluator(lab, params, targets), co);
  std::cout << "CALIBRATE_TWIN draw " << draw << " experiments " << experiments << " truth " << truth << " mean "
            << r.parameters[0].mean << " ci95 [" << r.parameters[0].ci95[0] << ", " << r.parameters[0].ci95[1]
            << "] loo_rmse " << r.surrogate.rmse << " within2sd " << r.surrogate.fraction_within_2sd << std::endl;
  return {truth, r.parameters[0]};
}

TEST(CalibrateTheTwin, TheIntervalCoversTheDrawnFrictionAndNarrowsWithExperiments) {
  int covered = 0;
  double width3 = 0.0;
  for (const std::uint64_t draw : {11U, 12U, 13U, 14U, 15U}) {
    const SynthResult r = calibrate_synthetic(draw, 3);
    covered += (r.truth >= r.posterior.ci95[0] && r.truth <= r.posterior.ci95[1]) ? 1 : 0;
    if (draw == 11U) width3 = r.posterior.ci95[1] - r.posterior.ci95[0];
  }
  // 0.95^5 = 0.77 for all five: "all" would be a 23 % false alarm; 4 of 5 fails 2 % of the time.
  EXPECT_GE(covered, 4) << covered << " of 5 draws covered";
  const SynthResult one = calibrate_synthetic(11U, 1);
  EXPECT_LT(width3, one.posterior.ci95[1] - one.posterior.ci95[0]);
}

}  // namespace
}  // namespace rigtwin::test
