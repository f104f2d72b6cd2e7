// The twin's prediction (twin/prediction.hpp) from replica runs, on synthetic strobe series of a
// known compaction law (Philippe & Bideau, Europhys. Lett. 60, 677, 2002, stretched exponential)
// with noise: the combined value lies within its stated u of the law's value at the target
// time, u holds the replicas' scatter and the extrapolation, bad durations and series without a
// usable fit are refused; the strobe phase (docs/twin.md "Stroboscopic series") and the replica
// seeds; and the experiment's twin with replicas and the stop rule end to end (real DEM runs).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "rigtwin/twin/prediction.hpp"
#include "rigtwin/twin/size_error.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

// rho(t) = rho_f - (rho_f - rho_0) exp(-(t / tau)^beta).
double kww(double t) { return 0.60 - (0.60 - 0.55) * std::exp(-std::pow(t / 0.4, 0.7)); }

db::SimulationRecord synthetic_run(std::uint32_t seed, std::size_t readings, double noise, bool settled) {
  db::SimulationRecord r;
  r.id = 0;
  r.content_hash = "run" + std::to_string(seed);
  r.particle_count = 800;
  std::mt19937 gen(seed);
  std::normal_distribution<double> n(0.0, noise);
  db::SimulationSeries s{cStrobeBulkSeries, {}, {}};
  for (std::size_t k = 0; k < readings; ++k) {
    const double t = 0.05 * static_cast<double>(k + 1);  // 20 Hz, one reading per cycle
    s.t_s.push_back(t);
    s.values.push_back(kww(t) + n(gen));
  }
  s.t_s.push_back(0.05 * static_cast<double>(readings + 1));
  s.values.push_back(std::numeric_limits<double>::quiet_NaN());  // a reading that was not measurable: dropped
  r.series.push_back(s);
  r.results.push_back({"converged", settled ? 1.0 : 0.0, ""});
  return r;
}

TEST(TwinPrediction, ReplicasCombineIntoAValueWithinItsUncertainty) {
  // Three replicas of 120 readings (6 s) extrapolated to 30 s: the truth within 3 u.
  const std::vector<db::SimulationRecord> runs = {synthetic_run(1, 120, 5e-4, true), synthetic_run(2, 120, 5e-4, true),
                                                  synthetic_run(3, 120, 5e-4, false)};
  const TwinPrediction p = predict(runs, 30.0, std::nullopt, "0.0.0+gtest");
  const db::PredictionRecord& r = p.record;
  EXPECT_EQ(r.replicas, 3);
  ASSERT_EQ(r.replica_rows.size(), 3u);
  EXPECT_FALSE(r.converged);  // replica 3 ran to its cap
  EXPECT_EQ(r.particles, 800);
  EXPECT_DOUBLE_EQ(r.extrapolated_to_s, 30.0);
  EXPECT_GT(r.u, 0.0);
  // No run holds a container correction: the raw reading, with the raw size law's error in u.
  const SizeError size = size_error(800, cSizeLawRaw);
  EXPECT_DOUBLE_EQ(r.size_error, size.value);
  EXPECT_DOUBLE_EQ(r.size_error_u, size.u);
  EXPECT_DOUBLE_EQ(r.u_size, size.u_size);
  EXPECT_NEAR(r.u, std::sqrt(r.u_replicas * r.u_replicas + r.u_extrapolation * r.u_extrapolation +
                             r.u_size * r.u_size), 1e-15);
  EXPECT_LT(std::abs(r.value - kww(30.0)), 3.0 * r.u) << r.value << " vs " << kww(30.0) << " u " << r.u;
  // informative: the law is well determined by 6 s of readings (the size error aside)
  EXPECT_LT(std::sqrt(r.u * r.u - r.u_size * r.u_size), 0.02);
  double mean = 0.0;
  for (const auto& x : r.replica_rows) {
    EXPECT_TRUE(std::isfinite(x.value));
    EXPECT_FALSE(x.law.empty());
    mean += x.value / 3.0;
  }
  EXPECT_NEAR(r.value, mean, 1e-15);
  for (const ReplicaFit& f : p.fits) EXPECT_EQ(f.t_s.size(), 120u);  // the NaN reading left out
  EXPECT_NE(r.detail_json.find("u_contains"), std::string::npos);
  EXPECT_NE(prediction_line(r).find("at 30 s"), std::string::npos) << prediction_line(r);
  EXPECT_NE(prediction_line(r).find("3 replicas"), std::string::npos);
  // The hash follows the runs and the duration.
  EXPECT_EQ(predict(runs, 30.0, std::nullopt, "0.0.0+gtest").record.content_hash, r.content_hash);
  EXPECT_NE(predict(runs, 20.0, std::nullopt, "0.0.0+gtest").record.content_hash, r.content_hash);
}

// The container correction (docs/twin.md "The container's size"): each replica's run stores its
// correction; the prediction adds their mean, its u holds their standard error, raw_value keeps
// the twin's own value, and asking for no correction (or a replica without one) leaves it raw.
TEST(TwinPrediction, ContainerCorrectionShiftsTheValueAndJoinsU) {
  std::vector<db::SimulationRecord> runs = {synthetic_run(1, 120, 5e-4, true), synthetic_run(2, 120, 5e-4, true),
                                            synthetic_run(3, 120, 5e-4, true)};
  const std::vector<double> c = {0.060, 0.066, 0.069};
  for (std::size_t k = 0; k < runs.size(); ++k) runs[k].results.push_back({cContainerCorrectionResult, c[k], ""});
  const db::PredictionRecord raw = predict(runs, 30.0, std::nullopt, "v", ContainerCorrection::none).record;
  const db::PredictionRecord cor = predict(runs, 30.0, std::nullopt, "v").record;
  EXPECT_EQ(raw.correction, "none");
  EXPECT_DOUBLE_EQ(raw.value, raw.raw_value);
  EXPECT_EQ(cor.correction, "wall_layer");
  EXPECT_DOUBLE_EQ(cor.raw_value, raw.value);
  const double mean = (c[0] + c[1] + c[2]) / 3.0;
  EXPECT_NEAR(cor.value, raw.value + mean, 1e-15);
  double var = 0.0;
  for (const double x : c) var += (x - mean) * (x - mean);
  const double u_corr = std::hypot(std::sqrt(var / 2.0 / 3.0), cWallLayerModelU);
  // The corrected value carries the corrected value's size law, the raw one the raw law's.
  EXPECT_DOUBLE_EQ(cor.size_error, size_error(800, cSizeLawCorrected).value);
  EXPECT_DOUBLE_EQ(raw.size_error, size_error(800, cSizeLawRaw).value);
  EXPECT_NEAR(cor.u, std::sqrt(raw.u * raw.u - raw.u_size * raw.u_size + u_corr * u_corr + cor.u_size * cor.u_size),
              1e-15);
  EXPECT_NE(cor.content_hash, raw.content_hash);
  EXPECT_NE(prediction_line(cor).find("in the real container"), std::string::npos) << prediction_line(cor);
  // One replica without a correction (its bed had no core): no correction at all, said so.
  runs[1].results.pop_back();
  EXPECT_EQ(predict(runs, 30.0, std::nullopt, "v").record.correction, "none");
}

TEST(TwinPrediction, OneReplicaHasNoScatterTerm) {
  const TwinPrediction p = predict({synthetic_run(4, 80, 5e-4, true)}, 10.0, std::nullopt, "v");
  EXPECT_EQ(p.record.u_replicas, 0.0);
  EXPECT_DOUBLE_EQ(p.record.u, std::hypot(p.record.u_extrapolation, p.record.u_size));
  EXPECT_TRUE(p.record.converged);
}

TEST(TwinPrediction, BadDurationAndUnfittableSeriesAreRefused) {
  const std::vector<db::SimulationRecord> runs = {synthetic_run(5, 40, 5e-4, true)};
  for (const double d : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    try {
      (void)predict(runs, d, std::nullopt, "v");
      ADD_FAILURE() << "no error for " << d;
    } catch (const TwinError& e) {
      EXPECT_EQ(e.subject(), Subject::duration);
    }
  }
  // Four readings: no law can be fitted (n >= 7 for 4 parameters with the scatter estimated).
  try {
    (void)predict({synthetic_run(6, 4, 5e-4, true)}, 30.0, std::nullopt, "v");
    ADD_FAILURE() << "no error";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::stop_rule);
    EXPECT_NE(e.message().find("vibrate longer"), std::string::npos) << e.message();
  }
  // One replica unfittable among usable ones: left out of the value, named in its row.
  const TwinPrediction p = predict({synthetic_run(7, 60, 5e-4, true), synthetic_run(8, 3, 5e-4, true)}, 30.0,
                                   std::nullopt, "v");
  EXPECT_TRUE(std::isfinite(p.record.replica_rows[0].value));
  EXPECT_TRUE(std::isnan(p.record.replica_rows[1].value));
  EXPECT_FALSE(p.fits[1].failure.empty());
  EXPECT_DOUBLE_EQ(p.record.value, p.record.replica_rows[0].value);
}

// The size error's law (twin/size_error.hpp): e(N) = c N^(-1/3), so eight times the particles
// halve it; u_size holds e and its u; the measured laws are finite, and the container correction
// leaves a smaller trend than the raw reading's (docs/twin_size.json).
TEST(SizeError, ScalesAsTheCubeRootOfTheParticleCount) {
  const SizeLaw law{-0.6, 0.1};
  const SizeError a = size_error(1000, law), b = size_error(8000, law);
  EXPECT_NEAR(a.value, -0.06, 1e-15);
  EXPECT_NEAR(a.u, 0.01, 1e-15);
  EXPECT_NEAR(b.value, a.value / 2.0, 1e-15);
  EXPECT_NEAR(b.u, a.u / 2.0, 1e-15);
  EXPECT_NEAR(a.u_size, std::hypot(0.06, 0.01), 1e-15);
  for (const SizeLaw& m : {cSizeLawCorrected, cSizeLawRaw}) {
    EXPECT_TRUE(std::isfinite(m.c));
    EXPECT_GT(m.c_u, 0.0);
  }
  EXPECT_LT(std::abs(cSizeLawCorrected.c), std::abs(cSizeLawRaw.c));
}

TEST(StrobePlan, UpwardZeroCrossingOfTheReferenceAxisAfterTheRamp) {
  for (const double phi : {0.0, 0.4, std::numbers::pi / 2.0, -2.5, 3.1}) {
    const StrobePlan p = strobe_plan({{'x', 0.2e-3, 20.0, 1.0}, {'z', 0.3e-3, 30.0, phi}});
    EXPECT_EQ(p.axis, 'z');
    EXPECT_DOUBLE_EQ(p.period_s, 1.0 / 30.0);
    const double arg = 2.0 * std::numbers::pi * 30.0 * p.first_s + phi;
    EXPECT_NEAR(std::sin(arg), 0.0, 1e-9) << phi;
    EXPECT_GT(std::cos(arg), 0.0) << phi;                       // moving up
    EXPECT_GE(p.first_s, 1.0 / 20.0 - 1e-12) << phi;            // after the ramp (one period of 20 Hz)
    EXPECT_LT(p.first_s, 1.0 / 20.0 + 1.0 / 30.0 + 1e-12) << phi;  // the first crossing after it
  }
  // Without z: the lowest frequency moving axis.
  const StrobePlan h = strobe_plan({{'x', 0.2e-3, 25.0, 0.0}, {'y', 0.2e-3, 20.0, 0.0}});
  EXPECT_EQ(h.axis, 'y');
  EXPECT_DOUBLE_EQ(h.period_s, 1.0 / 20.0);
}

TEST(ReplicaSeed, ReplicaZeroKeepsTheSeedOthersAreDistinct) {
  EXPECT_EQ(replica_seed(12345, 0), 12345u);
  std::set<std::uint64_t> seen{12345};
  for (int k = 1; k <= 1000; ++k) EXPECT_TRUE(seen.insert(replica_seed(12345, k)).second) << k;
  EXPECT_NE(replica_seed(12345, 1), replica_seed(12346, 1));
}

TEST(TwinExperimentPrediction, ReplicasOnBedsOfTheirOwnWithTheStopRule) {
  test::SettledLab lab;
  (void)test::write_sine_run(lab.conn(), 1, {{"top.z", 0.3e-3, 40.0, 0.3, 2e-6}});
  TwinOptions o = test::predict_options();
  o.replicas = 2;
  o.cycles = 12.0;
  o.settle_window_cycles = 2.0;
  o.settle_tolerance = 1e6;  // settles as soon as the rule may look: at the 8th reading
  PredictionRequest req;
  req.jobs = 2;
  const ExperimentTwin t = twin_experiment(lab.conn(), lab.context(), 1, o, req);
  ASSERT_EQ(t.beds.size(), 2u);
  EXPECT_TRUE(t.beds[0].reused);   // replica 0: the lab's bed (seed unchanged)
  EXPECT_FALSE(t.beds[1].reused);  // replica 1: a bed of its own
  EXPECT_NE(t.beds[0].checkpoint_path, t.beds[1].checkpoint_path);
  ASSERT_EQ(t.runs.size(), 2u);
  EXPECT_NE(t.runs[0].simulation_id, t.runs[1].simulation_id);
  for (const TwinRunOutcome& r : t.runs) {
    EXPECT_EQ(r.record.result("converged"), 1.0);
    EXPECT_EQ(r.record.result("strobe_samples"), static_cast<double>(cMinStrobeReadings));
  }
  const db::PredictionRecord& p = t.prediction.record;
  EXPECT_GT(p.id, 0);
  EXPECT_TRUE(p.converged);
  EXPECT_EQ(p.replicas, 2);
  EXPECT_DOUBLE_EQ(p.extrapolated_to_s, 30.0);  // the experiment's stored duration
  EXPECT_GT(p.u_replicas, 0.0);
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM twin_predictions"), 1);
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM twin_prediction_replicas"), 2);
  // Asked again: every run and the prediction reused.
  const ExperimentTwin again = twin_experiment(lab.conn(), lab.context(), 1, o, req);
  EXPECT_TRUE(again.prediction.reused);
  EXPECT_EQ(again.prediction.record.id, p.id);
  EXPECT_TRUE(again.runs[1].reused);
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM twin_predictions"), 1);
  // Another duration: a new prediction from the same runs.
  req.duration_s = 10.0;
  const ExperimentTwin other = twin_experiment(lab.conn(), lab.context(), 1, o, req);
  EXPECT_FALSE(other.prediction.reused);
  EXPECT_TRUE(other.runs[0].reused);
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM twin_predictions"), 2);
}

TEST(TwinExperimentPrediction, ZeroReplicasAndACapShorterThanTheRuleAreRefusedBeforeAnyRun) {
  test::SettledLab lab;
  (void)test::write_sine_run(lab.conn(), 1, {{"top.z", 0.3e-3, 40.0, 0.3, 2e-6}});
  const std::int64_t before = test::count_rows(lab.conn(), "SELECT count(*) FROM simulations");
  TwinOptions o = test::predict_options();
  o.replicas = 0;
  try {
    (void)twin_experiment(lab.conn(), lab.context(), 1, o);
    ADD_FAILURE() << "no error";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::replicas);
  }
  o = test::predict_options();
  o.settle_window_cycles = 6.0;  // two windows of 6 cycles > the cap of 8
  try {
    (void)twin_experiment(lab.conn(), lab.context(), 1, o);
    ADD_FAILURE() << "no error";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::stop_rule);
  }
  EXPECT_EQ(test::count_rows(lab.conn(), "SELECT count(*) FROM simulations"), before);
}

}  // namespace
}  // namespace rigtwin::twin
