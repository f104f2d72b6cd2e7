// Interpolated FFT (Hann window, Grandke 1983 two-bin interpolation) and the uniform resampling
// used for non-uniform or gappy records.
#include "rigtwin/daq/spectrum.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rigtwin/model/error.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq {
namespace {

using test::make_record;
using test::SineTruth;

TEST(FastFftSize, LargestSmoothMultipleOfFour) {
  EXPECT_EQ(fast_fft_size(4), 4u);
  EXPECT_EQ(fast_fft_size(1000), 1000u);   // 2^3 5^3
  EXPECT_EQ(fast_fft_size(1023), 1000u);
  EXPECT_EQ(fast_fft_size(300000), 300000u);  // 2^5 3 5^5
  EXPECT_EQ(fast_fft_size(300001) % 4, 0u);
  EXPECT_LE(fast_fft_size(300001), 300001u);
}

TEST(SpectralPeak, OffBinToneRecoveredToAThousandthOfABin) {
  // Grandke's ratio is exact for one complex tone in a periodic Hann window; the residual error
  // comes from the negative-frequency image, small for many cycles.
  for (double f : {48.7, 101.3, 250.05, 12.49}) {
    const SineTruth s{1.0, f, 0.3, 0.5};
    const auto r = make_record(s, 5000.0, 2.0, 0.0, 1);
    const SpectralPeak p = estimate_spectral_peak(r.t, r.y);
    EXPECT_FALSE(p.resampled);
    EXPECT_NEAR(p.frequency_hz, f, 1e-3 * p.bin_width_hz) << f;
    EXPECT_NEAR(p.amplitude, 1.0, 0.01) << f;  // scalloping corrected
    EXPECT_LE(std::abs(p.bin_offset), 0.5);
  }
}

TEST(SpectralPeak, IgnoresOffsetAndLinearDrift) {
  auto r = make_record(SineTruth{1e-3, 31.0, 0.0, 5e-3}, 2000.0, 3.0, 1e-5, 2);
  for (std::size_t i = 0; i < r.y.size(); ++i) r.y[i] += 4e-3 * r.t[i];  // drift 4x A per s
  const SpectralPeak p = estimate_spectral_peak(r.t, r.y);
  EXPECT_NEAR(p.frequency_hz, 31.0, 0.02 * p.bin_width_hz);
}

TEST(SpectralPeak, NonUniformAndGappyRecordIsResampled) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  const SineTruth s{1.0, 77.7, 1.0, 0.0};
  std::vector<double> t, y;
  for (int i = 0; i < 10000; ++i) {
    const double ti = (i + jitter(rng)) / 5000.0;
    t.push_back(ti);
    y.push_back(i % 97 == 0 ? test::kNaN : test::sine_value(s, ti));
  }
  const SpectralPeak p = estimate_spectral_peak(t, y);
  EXPECT_TRUE(p.resampled);
  EXPECT_NEAR(p.frequency_hz, 77.7, 0.05 * p.bin_width_hz);
}

TEST(MakeUniform, RejectsBadInput) {
  const std::vector<double> t{0, 1, 2, 3, 4}, y{0, 1, 0, -1};
  EXPECT_THROW((void)make_uniform(t, y), InputError);  // length mismatch
  const std::vector<double> t2{0, 1, 1, 3}, y2{0, 1, 0, -1};
  EXPECT_THROW((void)make_uniform(t2, y2), InputError);  // time not increasing
  const std::vector<double> t3{0, 1, 2, 3}, y3{0, test::kNaN, 0, -1};
  EXPECT_THROW((void)make_uniform(t3, y3), InputError);  // 3 finite samples
}

TEST(MakeUniform, UniformInputIsPassedThrough) {
  const auto r = make_record(SineTruth{}, 1000.0, 0.1, 0.0, 4, 2.5);
  const UniformSeries u = make_uniform(r.t, r.y);
  EXPECT_FALSE(u.resampled);
  EXPECT_DOUBLE_EQ(u.t0_s, 2.5);
  EXPECT_NEAR(u.dt_s, 1e-3, 1e-15);
  EXPECT_EQ(u.values, r.y);
}

}  // namespace
}  // namespace rigtwin::daq
