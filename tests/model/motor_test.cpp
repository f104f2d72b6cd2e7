// Motor speed against inverter frequency (seed paper Eq. 2) and the slip fit.
#include "rigtwin/model/motor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {
namespace {

TEST(Motor, Eq2WorkedExample2880RpmAt50HzRunAt30Hz) {
  // Eq. 2 by hand: n = 2880 * 30 / (60 * 50) = 28.8 rev/s = 1728 r/min.
  const MotorModel m{{2880.0, 50.0}, 0.0};
  EXPECT_NEAR(m.speed_rev_s(30.0), 28.8, 1e-12);
  EXPECT_NEAR(m.speed_rpm(30.0), 1728.0, 1e-9);
  EXPECT_NEAR(m.excitation_frequency_hz(30.0), 28.8, 1e-12);  // one excitation per revolution
  EXPECT_NEAR(m.inverter_frequency_for_hz(28.8), 30.0, 1e-12);
}

TEST(Motor, ExtraSlipLowersSpeedProportionally) {
  const MotorModel m{{2880.0, 50.0}, 0.02};
  EXPECT_NEAR(m.speed_rev_s(30.0), 28.8 * 0.98, 1e-12);
  EXPECT_NEAR(m.inverter_frequency_for_hz(m.excitation_frequency_hz(42.0)), 42.0, 1e-12);
}

TEST(Motor, BadInputNamesTheField) {
  MotorModel m{{2880.0, 50.0}, 0.0};
  try {
    (void)m.speed_rev_s(-1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "inverter_frequency_hz");
  }
  m.slip = 1.0;
  EXPECT_THROW((void)m.speed_rev_s(30.0), InputError);
  m.slip = 0.0;
  m.rating.rated_frequency_hz = 0.0;
  try {
    (void)m.speed_rev_s(30.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "rated_frequency_hz");
  }
  m.rating = {std::nan(""), 50.0};
  EXPECT_THROW((void)m.speed_rpm(30.0), InputError);
}

TEST(Motor, FitRecoversKnownSlipFromNoisySyntheticData) {
  // Truth: nameplate 2880 r/min at 50 Hz, extra slip 3 %, so k = 0.96 * 0.97 = 0.9312 Hz/Hz.
  // Measurements with Gaussian noise sigma = 0.02 Hz at 10 settings; the fit's own standard
  // uncertainty u(s) = sigma / (k_nom sqrt(sum f^2)) ~ 2e-4 and the recovered slip must be within
  // 4 u of the truth.
  const MotorRating plate{2880.0, 50.0};
  const double slip = 0.03;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<MotorSample> samples;
  for (double f = 10.0; f <= 55.0; f += 5.0) {
    samples.push_back({f, (1.0 - slip) * 0.96 * f + noise(rng)});
  }
  const MotorFit fit = fit_motor(plate, samples);
  EXPECT_EQ(fit.sample_count, samples.size());
  ASSERT_GT(fit.slip_standard_uncertainty, 0.0);
  EXPECT_LT(fit.slip_standard_uncertainty, 1e-3);
  EXPECT_NEAR(fit.slip, slip, 4.0 * fit.slip_standard_uncertainty);
  EXPECT_NEAR(fit.residual_rms_hz, 0.02, 0.015);
  EXPECT_NEAR(fit.effective_rated_speed_rpm, 2880.0 * (1.0 - fit.slip), 1e-9);
  EXPECT_NEAR(fit.model(plate).excitation_frequency_hz(30.0), (1.0 - fit.slip) * 28.8, 1e-12);
}

TEST(Motor, ExactDataGivesExactSlipAndZeroResidual) {
  const MotorRating plate{2880.0, 50.0};
  const std::vector<MotorSample> samples{{30.0, 28.5}, {40.0, 38.0}};  // k = 0.95 exactly
  const MotorFit fit = fit_motor(plate, samples);
  EXPECT_NEAR(fit.slip, 1.0 - 0.95 / 0.96, 1e-14);
  EXPECT_NEAR(fit.effective_rated_speed_rpm, 0.95 * 3000.0, 1e-9);
  EXPECT_NEAR(fit.residual_rms_hz, 0.0, 1e-12);
  EXPECT_NEAR(fit.slip_standard_uncertainty, 0.0, 1e-12);
}

TEST(Motor, OneSampleHasNoResidualDegreesOfFreedom) {
  const std::vector<MotorSample> one{{30.0, 28.5}};
  const MotorFit fit = fit_motor({2880.0, 50.0}, one);
  EXPECT_NEAR(fit.slip, 1.0 - 28.5 / 28.8, 1e-14);
  EXPECT_TRUE(std::isnan(fit.slip_standard_uncertainty));
}

TEST(Motor, FitRejectsBadSamplesByIndex) {
  EXPECT_THROW((void)fit_motor({2880.0, 50.0}, std::vector<MotorSample>{}), InputError);
  const std::vector<MotorSample> bad{{30.0, 28.5}, {40.0, -1.0}};
  try {
    (void)fit_motor({2880.0, 50.0}, bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "samples[1].measured_frequency_hz");
  }
}

}  // namespace
}  // namespace rigtwin::model
