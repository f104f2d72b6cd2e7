// Monte Carlo check of the four-parameter fit against the Cramer-Rao bound
// (reference-physics.md "Sine fitting"; issue 4: "spread within 1.5x the CRB"). Over many noise
// seeds of one clean synthetic signal, the sample standard deviation of each estimate is
// compared with the bound's standard deviation. An efficient estimator gives ratios near 1;
// the lower limit 0.8 catches a broken bound or a fit that ignores the data's noise (with 200
// seeds the sample std is uncertain by ~5 %).
#include "rigtwin/daq/cramer_rao.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/model/error.hpp"
#include "crb_monte_carlo.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq {
namespace {

using test::CrbCase;
using test::SineTruth;

TEST(SineCramerRao, BoundFormulas) {
  // N = 1000, Fs = 1 kHz, A = 1, sigma = 0.1: eta = 50.
  const SineCramerRaoBound b = sine_cramer_rao_bound(1000, 1000.0, 1.0, 0.1);
  EXPECT_NEAR(b.amplitude_std, std::sqrt(2.0 * 0.01 / 1000.0), 1e-15);
  const double var_f = 12.0 * 1e6 / (std::pow(2.0 * model::kPi, 2) * 50.0 * 1000.0 * (1e6 - 1.0));
  EXPECT_NEAR(b.frequency_std_hz, std::sqrt(var_f), 1e-15);
  EXPECT_NEAR(b.phase_std_rad, std::sqrt(2.0 * 1999.0 / (50.0 * 1000.0 * 1001.0)), 1e-15);
  EXPECT_THROW((void)sine_cramer_rao_bound(3, 1000.0, 1.0, 0.1), InputError);
  EXPECT_THROW((void)sine_cramer_rao_bound(100, 1000.0, 1.0, 0.0), InputError);
  EXPECT_THROW((void)sine_cramer_rao_bound(100, -1.0, 1.0, 0.1), InputError);
}

TEST(SineCramerRao, FourParameterSpreadWithinOneAndAHalfBounds) {
  // 1000 samples at 5 kHz of a 0.5 mm, 123.4 Hz sine (24.7 cycles), SNR eta = 50; 200 seeds.
  const CrbCase c{SineTruth{0.5e-3, 123.4, 0.7, 0.2e-3}, 5000.0, 1000, 0.1 * 0.5e-3};
  test::check_ratios(test::monte_carlo(c, 200), "N=1000 eta=50 200 seeds");
}

}  // namespace
}  // namespace rigtwin::daq
