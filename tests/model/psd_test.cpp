// Particle size distributions (seed paper Eq. 3-7): pdf, cdf, quantile, truncation, seeded
// sampling and the measured table. Moments are in psd_stats_test.cpp.
#include "rigtwin/model/psd.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rigtwin/model/error.hpp"
#include "units.hpp"

namespace rigtwin::model {
namespace {

using test::um;

TEST(Psd, InverseNormalMatchesTabulatedQuantiles) {
  // Reference values: standard normal quantiles to 16 digits (e.g. Wichura, AS 241, Appl.
  // Statist. 37, 477 (1988), Table; also scipy.special.ndtri). Tolerance 1e-13 relative. Upper-tail
  // cases use p whose complement is exact in binary (0.975, 0.9, 0.999 lose < 1e-14 in z).
  struct Case { double p, z; };
  for (const Case c : {Case{0.975, 1.959963984540054}, Case{0.9, 1.2815515655446004},
                       Case{0.999, 3.090232306167814}, Case{0.001, -3.090232306167814},
                       Case{1e-10, -6.361340902404056}, Case{1e-6, -4.753424308822899},
                       Case{0.25, -0.6744897501960817}}) {
    EXPECT_NEAR(standard_normal_quantile(c.p), c.z, 1e-13 * std::abs(c.z)) << "p=" << c.p;
  }
  EXPECT_EQ(standard_normal_quantile(0.5), 0.0);
  EXPECT_EQ(standard_normal_quantile(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(standard_normal_quantile(1.5)));
}

TEST(Psd, InverseNormalRoundTripsToTwelveDigits) {
  // Phi(Phi^-1(p)) = p to 1e-12 relative over the whole range used by sampling, including the
  // switch points of Acklam's approximation (0.02425, 0.97575).
  for (double p : {1e-300, 1e-15, 1e-6, 0.02, 0.02425, 0.02426, 0.1, 0.3, 0.5, 0.7, 0.97575, 0.98, 0.999}) {
    EXPECT_NEAR(standard_normal_cdf(standard_normal_quantile(p)), p, 1e-12 * p) << "p=" << p;
  }
  for (double q : {1e-12, 1e-8, 1e-4}) {  // upper tail: compare 1 - p
    const double z = standard_normal_quantile(1.0 - q);
    EXPECT_NEAR(standard_normal_cdf(-z), q, 1e-12 + 1e-4 * q) << "q=" << q;  // 1 - q rounds
  }
}

// Composite Simpson on [a, b] with n (even) intervals: an integrator independent of the
// Gauss-Legendre rule the library uses.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

TEST(Psd, PdfIntegratesToOneAndMatchesCdf) {
  const std::vector<SizeDistribution> dists{
      SizeDistribution::gaussian(30 * um, 6 * um),         // Eq. 3 with 1/sigma
      SizeDistribution::gaussian(10 * um, 6 * um),         // clipped at 0 (mean - 3 sigma < 0)
      SizeDistribution::lognormal(30 * um, 1.2),           // Eq. 6, density in d (1/d)
      SizeDistribution::lognormal(30 * um, 1.8, 5.0),
      SizeDistribution(GaussianSize{30 * um, 6 * um}, 25 * um, 60 * um),
  };
  for (const auto& d : dists) {
    SCOPED_TRACE(d.name() + " [" + std::to_string(d.min_m()) + ", " + std::to_string(d.max_m()) + "]");
    const auto pdf = [&](double x) { return d.pdf(x); };
    EXPECT_NEAR(simpson(pdf, d.min_m(), d.max_m(), 20000), 1.0, 1e-9);
    const double mid = d.quantile(0.37);
    EXPECT_NEAR(simpson(pdf, d.min_m(), mid, 20000), d.cdf(mid), 1e-9);
    EXPECT_EQ(d.pdf(d.min_m() - 1 * um), 0.0);
    EXPECT_EQ(d.pdf(d.max_m() * 1.01), 0.0);
    EXPECT_EQ(d.cdf(d.min_m()), 0.0);
    EXPECT_EQ(d.cdf(d.max_m()), 1.0);
  }
}

TEST(Psd, GaussianPdfCarriesOneOverSigma) {
  // Untruncated peak of Eq. 3 with 1/sigma: 1 / (sqrt(2 pi) sigma); truncation at +-3 sigma
  // divides by Z = erf(3 / sqrt 2) = 0.99730020.
  const auto d = SizeDistribution::gaussian(30 * um, 6 * um);
  EXPECT_NEAR(d.pdf(30 * um), 1.0 / (std::sqrt(2.0 * 3.14159265358979323846) * 6 * um) / 0.9973002039367398,
              1e-6);
}

TEST(Psd, CdfQuantileRoundTrip) {
  const std::vector<SizeDistribution> dists{
      SizeDistribution::gaussian(30 * um, 6 * um), SizeDistribution::gaussian(10 * um, 6 * um),
      SizeDistribution::lognormal(30 * um, 1.2),
      SizeDistribution::measured({10 * um, 20 * um, 30 * um, 45 * um}, {0.0, 20.0, 70.0, 100.0})};
  for (const auto& d : dists) {
    SCOPED_TRACE(d.name());
    for (double p : {1e-9, 0.001, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999, 1.0 - 1e-9}) {
      EXPECT_NEAR(d.cdf(d.quantile(p)), p, 1e-12) << "p=" << p;
    }
    for (double f : {0.05, 0.3, 0.5, 0.8, 0.95}) {
      const double x = d.min_m() + f * (d.max_m() - d.min_m());
      EXPECT_NEAR(d.quantile(d.cdf(x)), x, 1e-12 * x) << "x=" << x;
    }
    EXPECT_EQ(d.quantile(0.0), d.min_m());
    EXPECT_EQ(d.quantile(1.0), d.max_m());
  }
}

TEST(Psd, LogNormalMedianIsGeometricMean) {
  // Eq. 6: d_g = d50, truncated symmetrically in ln d or not.
  for (double cut : {3.0, 2.0, 8.0}) {
    const auto d = SizeDistribution::lognormal(30 * um, 1.35, cut);
    EXPECT_NEAR(d.quantile(0.5), 30 * um, 1e-12 * 30 * um) << "cut=" << cut;
    EXPECT_NEAR(d.cdf(30 * um), 0.5, 1e-14);
    EXPECT_NEAR(d.min_m(), 30 * um / std::pow(1.35, cut), 1e-18);
  }
}

TEST(Psd, DefaultBoundsAreThreeSigmaClippedAtZero) {
  const auto g = SizeDistribution(GaussianSize{30 * um, 6 * um});
  EXPECT_NEAR(g.min_m(), 12 * um, 1e-18);
  EXPECT_NEAR(g.max_m(), 48 * um, 1e-18);
  EXPECT_EQ(SizeDistribution::gaussian(10 * um, 6 * um).min_m(), 0.0);
  const auto l = SizeDistribution(LogNormalSize{30 * um, 1.2});
  EXPECT_NEAR(l.max_m(), 30 * um * 1.728, 1e-15);
}

TEST(Psd, SamplesRespectTruncationBounds) {
  const SizeDistribution cut(GaussianSize{30 * um, 6 * um}, 25 * um, 40 * um);
  const auto s = cut.sample(200000, 11);
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  EXPECT_GE(*lo, 25 * um);
  EXPECT_LE(*hi, 40 * um);
  // The draws reach the ends: P(no draw below 25.01 um) = (1 - F(25.01))^N ~ 0.
  EXPECT_LT(*lo, 25.01 * um);
  EXPECT_GT(*hi, 39.99 * um);
  const auto two_sigma = SizeDistribution::gaussian(30 * um, 6 * um, 2.0).sample(100000, 3);
  EXPECT_GE(*std::min_element(two_sigma.begin(), two_sigma.end()), 18 * um);
  EXPECT_LE(*std::max_element(two_sigma.begin(), two_sigma.end()), 42 * um);
}

TEST(Psd, SameSeedSameSizesOtherSeedOtherSizes) {
  const auto d = SizeDistribution::gaussian(30 * um, 6 * um);
  const auto a = d.sample(1000, 42);
  const auto b = d.sample(1000, 42);
  const auto c = d.sample(1000, 43);
  EXPECT_EQ(a, b);  // bit for bit
  EXPECT_NE(a, c);
  EXPECT_EQ(d.sample(10, 42), std::vector<double>(a.begin(), a.begin() + 10));  // a prefix
}

TEST(Psd, SamplingIsDefinedBitForBit) {
  // The generator is the standard's mt19937_64: its 10000th output from the default seed is
  // fixed by [rand.predef] as 9981545732273789042.
  std::mt19937_64 ref;
  ref.discard(9999);
  EXPECT_EQ(ref(), 9981545732273789042ULL);
  EXPECT_EQ(uniform_from_bits(0), std::ldexp(1.0, -54));
  EXPECT_EQ(uniform_from_bits(~0ULL), 1.0 - std::ldexp(1.0, -54));
  // A one-segment table is uniform on [10, 20] um: its draws are 10 + 10 u exactly.
  const auto flat = SizeDistribution::measured({10 * um, 20 * um}, {0.0, 100.0});
  std::mt19937_64 rng(2024);
  const auto s = flat.sample(5, 2024);
  for (double x : s) EXPECT_NEAR(x, 10 * um + 10 * um * uniform_from_bits(rng()), 1e-20);
}

TEST(Psd, MeasuredTableRoundTrip) {
  // Rows come back exactly: cdf(row) = % / 100 and quantile(% / 100) = row.
  const std::vector<double> size{5 * um, 15 * um, 25 * um, 35 * um, 45 * um, 60 * um};
  const std::vector<double> pct{0.0, 10.0, 50.0, 50.0, 90.0, 100.0};  // a flat segment 25-35
  const auto d = SizeDistribution::measured(size, pct);
  for (std::size_t i = 0; i < size.size(); ++i) {
    EXPECT_NEAR(d.cdf(size[i]), pct[i] / 100.0, 1e-15) << i;
  }
  EXPECT_NEAR(d.quantile(0.10), 15 * um, 1e-18);
  EXPECT_NEAR(d.quantile(0.50), 25 * um, 1e-18);  // smallest d with F(d) >= 0.5
  EXPECT_NEAR(d.quantile(0.90), 45 * um, 1e-18);
  EXPECT_NEAR(d.quantile(0.30), 20 * um, 1e-18);  // linear in the CDF
  EXPECT_EQ(d.pdf(30 * um), 0.0);
  EXPECT_NEAR(d.pdf(20 * um), 0.40 / (10 * um), 1e-6);
  // No draw lands in the empty 25-35 um band.
  for (double x : d.sample(20000, 5)) EXPECT_FALSE(x > 25 * um && x < 35 * um) << x;
}

TEST(Psd, MonoSizeIsADelta) {
  const auto d = SizeDistribution::mono(30 * um);
  EXPECT_EQ(d.name(), "mono");
  EXPECT_EQ(d.cdf(29.9 * um), 0.0);
  EXPECT_EQ(d.cdf(30 * um), 1.0);
  EXPECT_EQ(d.quantile(0.3), 30 * um);
  EXPECT_TRUE(std::isinf(d.pdf(30 * um)));
  for (double x : d.sample(100, 1)) EXPECT_EQ(x, 30 * um);
  const auto st = d.stats();
  EXPECT_EQ(st.mean_m, 30 * um);
  EXPECT_EQ(st.std_m, 0.0);
  EXPECT_EQ(st.d10_m, 30 * um);
}

template <class F>
void expect_input_error(F f, const std::string& where, const std::string& fragment = "") {
  try {
    f();
    FAIL() << "expected InputError at " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(Psd, BadParametersNameTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_input_error([] { (void)SizeDistribution::gaussian(30 * um, 0.0); }, "std_m");
  expect_input_error([] { (void)SizeDistribution::gaussian(-30 * um, 6 * um); }, "mean_m");
  expect_input_error([&] { (void)SizeDistribution::gaussian(nan, 6 * um); }, "mean_m");
  expect_input_error([] { (void)SizeDistribution::gaussian(30 * um, 6 * um, 0.0); }, "cut_sigmas");
  expect_input_error([] { (void)SizeDistribution::lognormal(30 * um, 1.0); }, "geometric_std");
  expect_input_error([] { (void)SizeDistribution::mono(0.0); }, "diameter_m");
  expect_input_error([] { (void)SizeDistribution(GaussianSize{30 * um, 6 * um}, 40 * um, 30 * um); }, "max_m");
  expect_input_error([] { (void)SizeDistribution(MonoSize{30 * um}, 31 * um, 40 * um); }, "min_m");
  expect_input_error([] { (void)SizeDistribution::gaussian(30 * um, 6 * um).quantile(1.5); }, "p");
  // A truncation window in the table's flat band holds no probability.
  expect_input_error(
      [] { (void)SizeDistribution(MeasuredSize{{10 * um, 20 * um, 30 * um}, {0.0, 100.0, 100.0}}, 22 * um, 28 * um); },
      "max_m", "no probability");
}

TEST(Psd, BadMeasuredTableNamesTheRow) {
  expect_input_error([] { (void)SizeDistribution::measured({10 * um, 20 * um, 30 * um, 40 * um}, {0, 40, 35, 100}); },
                     "cumulative_percent[2]", "must not decrease");
  expect_input_error([] { (void)SizeDistribution::measured({10 * um, 30 * um, 20 * um}, {0, 50, 100}); },
                     "diameter_m[2]", "increase");
  expect_input_error([] { (void)SizeDistribution::measured({10 * um, 20 * um}, {5, 100}); }, "cumulative_percent[0]");
  expect_input_error([] { (void)SizeDistribution::measured({10 * um, 20 * um, 30 * um}, {0, 50, 99}); },
                     "cumulative_percent[2]", "100");
  expect_input_error([] { (void)SizeDistribution::measured({10 * um, 20 * um}, {0, 50, 100}); }, "cumulative_percent");
  expect_input_error([] { (void)SizeDistribution::measured({10 * um}, {0}); }, "diameter_m");
  expect_input_error([] { (void)SizeDistribution::measured({-1 * um, 20 * um}, {0, 100}); }, "diameter_m[0]");
}

}  // namespace
}  // namespace rigtwin::model
