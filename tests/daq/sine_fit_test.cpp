// IEEE Std 1057 three- and four-parameter sine fits (reference-physics.md "Sine fitting") on
// synthetic records with known A, f, phi and offset: clean, noisy, non-uniform, gappy, with
// outliers, too short; the fallback path; 3- vs 4-parameter agreement.
#include "rigtwin/daq/sine_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigtwin/daq/cramer_rao.hpp"
#include "rigtwin/model/error.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq {
namespace {

using test::make_record;
using test::phase_diff;
using test::SineTruth;

/// Every estimate within k of its own reported standard uncertainty of the truth.
void expect_within_uncertainty(const SineFitResult& r, const SineTruth& s, double k) {
  EXPECT_NEAR(r.amplitude_m, s.amplitude, k * r.amplitude_u_m);
  EXPECT_NEAR(r.frequency_hz, s.frequency_hz, k * r.frequency_u_hz);
  EXPECT_NEAR(phase_diff(r.phase_rad, s.phase_rad), 0.0, k * r.phase_u_rad);
  EXPECT_NEAR(r.offset_m, s.offset, k * r.offset_u_m);
}

TEST(SineFit4, CleanSignalRecoveredToRoundingLevel) {
  const SineTruth s;  // 0.5 mm, 48.7 Hz, 0.7 rad, 0.2 mm
  const auto rec = make_record(s, 5000.0, 2.0, 0.0, 1);
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.method, SineFitMethod::gauss_newton);
  EXPECT_FALSE(r.low_confidence);
  EXPECT_NEAR(r.amplitude_m, s.amplitude, 1e-12);
  EXPECT_NEAR(r.frequency_hz, s.frequency_hz, 1e-9);
  EXPECT_NEAR(phase_diff(r.phase_rad, s.phase_rad), 0.0, 1e-9);
  EXPECT_NEAR(r.offset_m, s.offset, 1e-12);
  EXPECT_LT(r.residual_rms_m, 1e-12);
  EXPECT_EQ(r.samples_used, 10000u);
  EXPECT_EQ(r.samples_rejected, 0u);
  EXPECT_LE(r.iterations, 10);
}

TEST(SineFit4, PhaseIsReferredToTimeZeroNotTheFirstSample) {
  const SineTruth s{1e-3, 20.3, -2.5, 0.0};
  const auto rec = make_record(s, 1000.0, 1.0, 0.0, 1, /*t0_s=*/12.345);
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_NEAR(phase_diff(r.phase_rad, s.phase_rad), 0.0, 1e-8);
  EXPECT_GT(r.phase_rad, -model::kPi);
  EXPECT_LE(r.phase_rad, model::kPi);
}

TEST(SineFit4, NoisySignalWithinFourUncertaintiesAndUncertaintyNearCramerRao) {
  const SineTruth s;
  const double sigma = 0.05 * s.amplitude;
  const auto rec = make_record(s, 5000.0, 2.0, sigma, 7);
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_TRUE(r.converged);
  expect_within_uncertainty(r, s, 4.0);
  EXPECT_NEAR(r.residual_rms_m, sigma, 0.05 * sigma);
  // The LS covariance is the CRB evaluated at the estimate (white Gaussian noise).
  const SineCramerRaoBound crb = sine_cramer_rao_bound(rec.t.size(), 5000.0, s.amplitude, sigma);
  EXPECT_NEAR(r.amplitude_u_m / crb.amplitude_std, 1.0, 0.1);
  EXPECT_NEAR(r.frequency_u_hz / crb.frequency_std_hz, 1.0, 0.1);
  EXPECT_NEAR(r.phase_u_rad / crb.phase_std_rad, 1.0, 0.1);
}

TEST(SineFit4, NonUniformSamplingUsedDirectly) {
  // +-40 % jitter on every time stamp: the LS fit uses the stamps as they are.
  const SineTruth s{0.8e-3, 33.3, 2.0, -0.1e-3};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> t, y;
  for (int i = 0; i < 6000; ++i) {
    t.push_back((i + jitter(rng)) / 3000.0);
    y.push_back(test::sine_value(s, t.back()) + 2e-5 * noise(rng));
  }
  const SineFitResult r = fit_sine_4param(t, y);
  EXPECT_TRUE(r.converged);
  expect_within_uncertainty(r, s, 4.0);
  EXPECT_NEAR(r.frequency_hz, s.frequency_hz, 1e-3);
}

TEST(SineFit4, MissingSamplesAreSkipped) {
  const SineTruth s;
  auto rec = make_record(s, 5000.0, 2.0, 2e-5, 5);
  std::size_t nan = 0;
  for (std::size_t i = 0; i < rec.y.size(); ++i) {
    const bool dropout = (i >= 3000 && i < 3500) || i % 13 == 0;  // a 0.1 s dropout + scattered
    if (dropout) {
      rec.y[i] = test::kNaN;
      ++nan;
    }
  }
  rec.y[17] = std::numeric_limits<double>::infinity();
  ++nan;
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_EQ(r.samples_missing, nan);
  EXPECT_EQ(r.samples_used + r.samples_rejected, rec.y.size() - nan);
  expect_within_uncertainty(r, s, 4.0);
}

TEST(SineFit4, HalfAPercentOfSpikesAreRejected) {
  const SineTruth s;
  const double sigma = 2e-5;
  auto rec = make_record(s, 5000.0, 2.0, sigma, 9);
  std::mt19937_64 rng(10);
  std::uniform_int_distribution<std::size_t> pick(0, rec.y.size() - 1);
  std::uniform_real_distribution<double> size(5.0, 20.0);
  const std::size_t spikes = rec.y.size() / 200;  // 0.5 %
  for (std::size_t k = 0; k < spikes; ++k) {
    rec.y[pick(rng)] += (k % 2 ? 1.0 : -1.0) * size(rng) * s.amplitude;
  }
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.samples_rejected, spikes * 9 / 10);  // (two picks may coincide)
  EXPECT_LE(r.samples_rejected, spikes + 20);       // and little of the clean data
  expect_within_uncertainty(r, s, 4.0);
  EXPECT_NEAR(r.residual_rms_m, sigma, 0.1 * sigma);

  SineFitOptions no_rejection;
  no_rejection.outlier_k_sigma = 0.0;
  const SineFitResult plain = fit_sine_4param(rec.t, rec.y, no_rejection);
  EXPECT_EQ(plain.samples_rejected, 0u);
  EXPECT_GT(plain.residual_rms_m, 10.0 * sigma);  // what the rejection protects against
}

TEST(SineFit4, FewerThanTwoCyclesIsFlaggedLowConfidence) {
  const SineTruth s{1e-3, 1.5, 0.4, 0.0};
  const auto rec = make_record(s, 1000.0, 1.0, 1e-6, 3);  // 1.5 cycles
  const SineFitResult r = fit_sine_4param(rec.t, rec.y);
  EXPECT_TRUE(r.low_confidence);
  EXPECT_LT(r.cycles, 2.0);
}

TEST(SineFit4, TooFewSamplesIsAnInputError) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6}, y{0, 1, 0, -1, 0, 1, 0};
  EXPECT_THROW((void)fit_sine_4param(t, y), InputError);
  const std::vector<double> y_short{0, 1};
  EXPECT_THROW((void)fit_sine_4param(t, y_short), InputError);
}

TEST(SineFit4, FallbackSearchRunsWhenGaussNewtonDoesNot) {
  // max_iterations = 0 stops Gauss-Newton before its first step, so the fallback must deliver,
  // here started a full bin off the true frequency.
  const SineTruth s;
  const auto rec = make_record(s, 5000.0, 2.0, 1e-5, 21);
  SineFitOptions o;
  o.max_iterations = 0;
  o.initial_frequency_hz = s.frequency_hz + 1.0 / 2.0;  // one bin = 1 / (2 s)
  const SineFitResult r = fit_sine_4param(rec.t, rec.y, o);
  EXPECT_EQ(r.method, SineFitMethod::concentrated_search);
  EXPECT_TRUE(r.converged);
  expect_within_uncertainty(r, s, 4.0);
  const SineFitResult gn = fit_sine_4param(rec.t, rec.y);
  EXPECT_EQ(gn.method, SineFitMethod::gauss_newton);
  EXPECT_NEAR(r.frequency_hz, gn.frequency_hz, 0.05 * gn.frequency_u_hz);
  EXPECT_NEAR(r.amplitude_m, gn.amplitude_m, 0.05 * gn.amplitude_u_m);
}

TEST(SineFit3, KnownFrequencyCleanAndNoisy) {
  const SineTruth s{0.3e-3, 60.0, -1.2, 1e-3};
  const auto clean = make_record(s, 4000.0, 1.0, 0.0, 1);
  const SineFitResult c = fit_sine_3param(clean.t, clean.y, s.frequency_hz);
  EXPECT_EQ(c.method, SineFitMethod::three_parameter);
  EXPECT_NEAR(c.amplitude_m, s.amplitude, 1e-13);
  EXPECT_NEAR(phase_diff(c.phase_rad, s.phase_rad), 0.0, 1e-10);
  EXPECT_NEAR(c.offset_m, s.offset, 1e-13);
  EXPECT_EQ(c.frequency_u_hz, 0.0);

  const double sigma = 1e-5;
  const auto noisy = make_record(s, 4000.0, 1.0, sigma, 2);
  const SineFitResult n = fit_sine_3param(noisy.t, noisy.y, s.frequency_hz);
  EXPECT_NEAR(n.amplitude_m, s.amplitude, 4.0 * n.amplitude_u_m);
  EXPECT_NEAR(phase_diff(n.phase_rad, s.phase_rad), 0.0, 4.0 * n.phase_u_rad);
  EXPECT_NEAR(n.offset_m, s.offset, 4.0 * n.offset_u_m);
  // Known f: var(A) = 2 sigma^2 / N exactly for whole cycles (IEEE 1057 / CRB).
  EXPECT_NEAR(n.amplitude_u_m, std::sqrt(2.0 / 4000.0) * sigma, 0.05 * std::sqrt(2.0 / 4000.0) * sigma);
  EXPECT_THROW((void)fit_sine_3param(noisy.t, noisy.y, 0.0), InputError);
}

TEST(SineFit, ThreeAndFourParameterFitsAgree) {
  // At the four-parameter frequency, the three-parameter fit is the same least-squares minimum.
  const SineTruth s;
  const auto rec = make_record(s, 5000.0, 3.0, 3e-5, 4);
  const SineFitResult four = fit_sine_4param(rec.t, rec.y);
  const SineFitResult three_at_fit = fit_sine_3param(rec.t, rec.y, four.frequency_hz);
  EXPECT_NEAR(three_at_fit.amplitude_m, four.amplitude_m, 1e-6 * four.amplitude_u_m);
  EXPECT_NEAR(phase_diff(three_at_fit.phase_rad, four.phase_rad), 0.0, 1e-6 * four.phase_u_rad);
  EXPECT_NEAR(three_at_fit.offset_m, four.offset_m, 1e-6 * four.offset_u_m);
  // At the true frequency they differ only within the four-parameter uncertainty.
  const SineFitResult three_true = fit_sine_3param(rec.t, rec.y, s.frequency_hz);
  EXPECT_NEAR(three_true.amplitude_m, four.amplitude_m, 2.0 * four.amplitude_u_m);
  EXPECT_NEAR(phase_diff(three_true.phase_rad, four.phase_rad), 0.0, 3.0 * four.phase_u_rad);
  // Known f removes the f-phi correlation: the 3-parameter phase is more certain.
  EXPECT_LT(three_true.phase_u_rad, four.phase_u_rad);
}

TEST(WrapPhase, IntoMinusPiPi) {
  EXPECT_DOUBLE_EQ(wrap_phase(0.5), 0.5);
  EXPECT_NEAR(wrap_phase(0.5 + 6.0 * model::kPi), 0.5, 1e-12);
  EXPECT_NEAR(wrap_phase(-model::kPi), model::kPi, 1e-15);
  EXPECT_NEAR(wrap_phase(3.5 * model::kPi), -0.5 * model::kPi, 1e-12);
}

}  // namespace
}  // namespace rigtwin::daq
