// Moments and percentiles of size distributions: analytic (closed forms of the truncated normal
// and the log-normal) and of large seeded samples against the analytic ones.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/psd.hpp"
#include "units.hpp"

namespace rigtwin::model {
namespace {

using test::um;
constexpr double cPi = 3.14159265358979323846;

double phi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * cPi); }

TEST(PsdStats, TruncatedGaussianMatchesClosedForm) {
  // Truncated normal on [a, b], alpha = (a - mu)/sigma, beta = (b - mu)/sigma, Z = Phi(beta) -
  // Phi(alpha) (Johnson, Kotz & Balakrishnan, Continuous Univariate Distributions, vol. 1, 13.10):
  //   mean = mu + sigma (phi(alpha) - phi(beta)) / Z
  //   var  = sigma^2 [1 + (alpha phi(alpha) - beta phi(beta)) / Z - ((phi(alpha) - phi(beta)) / Z)^2]
  struct Case { double mu, sigma, a, b; };
  for (const Case c : {Case{30 * um, 6 * um, 12 * um, 48 * um},    // the default +-3 sigma
                       Case{10 * um, 6 * um, 0.0, 28 * um},        // clipped at 0
                       Case{30 * um, 6 * um, 25 * um, 60 * um}}) {  // asymmetric
    const SizeDistribution d(GaussianSize{c.mu, c.sigma}, c.a, c.b);
    const double al = (c.a - c.mu) / c.sigma;
    const double be = (c.b - c.mu) / c.sigma;
    const double z = standard_normal_cdf(be) - standard_normal_cdf(al);
    const double mean = c.mu + c.sigma * (phi(al) - phi(be)) / z;
    const double r = (phi(al) - phi(be)) / z;
    const double var = c.sigma * c.sigma * (1.0 + (al * phi(al) - be * phi(be)) / z - r * r);
    const SizeStats s = d.stats();
    SCOPED_TRACE("a=" + std::to_string(c.a) + " b=" + std::to_string(c.b));
    EXPECT_NEAR(s.mean_m, mean, 1e-12 * mean);
    EXPECT_NEAR(s.std_m, std::sqrt(var), 1e-11 * std::sqrt(var));
    EXPECT_EQ(s.count, 0U);
    EXPECT_EQ(s.min_m, c.a);
    EXPECT_EQ(s.max_m, c.b);
  }
  // Symmetric truncation: no skew, d50 = mean (Eq. 5).
  const SizeStats sym = SizeDistribution::gaussian(30 * um, 6 * um).stats();
  EXPECT_NEAR(sym.skewness, 0.0, 1e-10);
  EXPECT_NEAR(sym.d50_m, 30 * um, 1e-12 * 30 * um);
  // d10 of the +-3 sigma truncation: Phi^-1(Phi(-3) + 0.1 Z) = -1.27875 sigma.
  const double z3 = standard_normal_cdf(3.0) - standard_normal_cdf(-3.0);
  EXPECT_NEAR(sym.d10_m, 30 * um + 6 * um * standard_normal_quantile(standard_normal_cdf(-3.0) + 0.1 * z3),
              1e-12 * 30 * um);
  EXPECT_GT(SizeDistribution(GaussianSize{10 * um, 6 * um}, 0.0, 28 * um).stats().skewness, 0.0);
}

TEST(PsdStats, WideLogNormalMatchesUntruncatedClosedForm) {
  // Log-normal with s = ln sigma_g (Aitchison & Brown 1957): mean = d_g exp(s^2/2),
  // var = (exp(s^2) - 1) d_g^2 exp(s^2), skewness = (exp(s^2) + 2) sqrt(exp(s^2) - 1).
  // Cut at 12 s the truncated mass is 4e-33 and the third moment's tail beyond 12 s is below
  // 1e-20 of the total for s <= 0.6.
  for (double sg : {1.2, 1.5, 1.8}) {
    const double s = std::log(sg);
    const double e = std::exp(s * s);
    const auto d = SizeDistribution::lognormal(30 * um, sg, 12.0);
    const SizeStats st = d.stats();
    SCOPED_TRACE("sigma_g=" + std::to_string(sg));
    EXPECT_NEAR(st.mean_m, 30 * um * std::sqrt(e), 1e-12 * st.mean_m);
    EXPECT_NEAR(st.std_m, 30 * um * std::sqrt((e - 1.0) * e), 1e-11 * st.std_m);
    EXPECT_NEAR(st.skewness, (e + 2.0) * std::sqrt(e - 1.0), 1e-9);
    EXPECT_NEAR(st.d50_m, 30 * um, 1e-12 * 30 * um);
    EXPECT_NEAR(st.d90_m, 30 * um * std::exp(s * 1.2815515655446004), 1e-11 * st.d90_m);
  }
}

TEST(PsdStats, MeasuredTableFromAGaussianReproducesItsMoments) {
  // Tabulate the +-3 sigma Gaussian's CDF at 121 sizes; the linear-in-CDF table's moments
  // differ from the Gaussian's by the interpolation error, O(h^2 f'') ~ 1e-4 relative here.
  const auto g = SizeDistribution::gaussian(30 * um, 6 * um);
  std::vector<double> size;
  std::vector<double> pct;
  for (int i = 0; i <= 120; ++i) {
    const double x = g.min_m() + (g.max_m() - g.min_m()) * i / 120.0;
    size.push_back(x);
    pct.push_back(i == 120 ? 100.0 : 100.0 * g.cdf(x));
  }
  const SizeStats m = SizeDistribution::measured(size, pct).stats();
  const SizeStats a = g.stats();
  EXPECT_NEAR(m.mean_m, a.mean_m, 1e-5 * a.mean_m);
  EXPECT_NEAR(m.std_m, a.std_m, 1e-3 * a.std_m);
  EXPECT_NEAR(m.skewness, 0.0, 1e-3);
  EXPECT_NEAR(m.d10_m, a.d10_m, 1e-3 * a.d10_m);
  EXPECT_NEAR(m.d90_m, a.d90_m, 1e-3 * a.d90_m);
}

TEST(PsdStats, UniformTableMomentsAreExact) {
  // One segment = uniform on [10, 20] um: mean 15, std 10/sqrt(12), skew 0, d10 = 11.
  const SizeStats s = SizeDistribution::measured({10 * um, 20 * um}, {0.0, 100.0}).stats();
  EXPECT_NEAR(s.mean_m, 15 * um, 1e-18);
  EXPECT_NEAR(s.std_m, 10 * um / std::sqrt(12.0), 1e-18);
  EXPECT_NEAR(s.skewness, 0.0, 1e-12);
  EXPECT_NEAR(s.d10_m, 11 * um, 1e-18);
}

// Large-sample check: 200 000 draws against the analytic truncated moments. Standard errors:
// mean sigma / sqrt(N); std sqrt((m4 - m2^2) / N) / (2 sigma) with m4 from the sample; skewness
// sqrt(6 / N) (its large-N value for near-normal shapes); a percentile q_p
// sqrt(p (1 - p) / N) / pdf(q_p). Every check at 5 standard errors.
void expect_sample_matches(const SizeDistribution& d, std::uint64_t seed) {
  constexpr std::size_t n = 200000;
  const auto draws = d.sample(n, seed);
  const SizeStats s = sample_stats(draws);
  const SizeStats a = d.stats();
  const double nd = static_cast<double>(n);
  double m2 = 0.0;
  double m4 = 0.0;
  for (double x : draws) {
    const double r = x - s.mean_m;
    m2 += r * r;
    m4 += r * r * r * r;
  }
  m2 /= nd;
  m4 /= nd;
  SCOPED_TRACE(d.name());
  EXPECT_EQ(s.count, n);
  EXPECT_NEAR(s.mean_m, a.mean_m, 5.0 * a.std_m / std::sqrt(nd));
  EXPECT_NEAR(s.std_m, a.std_m, 5.0 * std::sqrt((m4 - m2 * m2) / nd) / (2.0 * a.std_m));
  EXPECT_NEAR(s.skewness, a.skewness, 5.0 * std::sqrt(6.0 / nd));
  const double p[] = {0.1, 0.5, 0.9};
  const double got[] = {s.d10_m, s.d50_m, s.d90_m};
  const double want[] = {a.d10_m, a.d50_m, a.d90_m};
  for (int i = 0; i < 3; ++i) {
    const double se = std::sqrt(p[i] * (1.0 - p[i]) / nd) / d.pdf(want[i]);
    EXPECT_NEAR(got[i], want[i], 5.0 * se) << "p=" << p[i];
  }
  EXPECT_GE(s.min_m, a.min_m);
  EXPECT_LE(s.max_m, a.max_m);
}

TEST(PsdStats, LargeSampleMomentsMatchAnalytic) {
  expect_sample_matches(SizeDistribution::gaussian(30 * um, 6 * um), 1);
  expect_sample_matches(SizeDistribution::gaussian(10 * um, 6 * um), 2);  // clipped, skewed
  expect_sample_matches(SizeDistribution::lognormal(30 * um, 1.2), 3);
  expect_sample_matches(SizeDistribution::lognormal(30 * um, 1.6, 4.0), 4);
  expect_sample_matches(
      SizeDistribution::measured({10 * um, 20 * um, 30 * um, 45 * um}, {0.0, 20.0, 70.0, 100.0}), 5);
}

TEST(PsdStats, GeometricStdOfLogNormalSampleIsSigmaG) {
  // Eq. 7 on 200 000 draws of an (8 s cut, effectively untruncated) log-normal: ln sigma_g has
  // standard error s / sqrt(2N); check at 5 of them.
  const double sg = 1.35;
  const auto draws = SizeDistribution::lognormal(30 * um, sg, 8.0).sample(200000, 9);
  const double s = std::log(sg);
  EXPECT_NEAR(std::log(geometric_std(draws)), s, 5.0 * s / std::sqrt(2.0 * 200000.0));
}

TEST(PsdStats, SampleStatsOfASmallKnownSample) {
  // {1..5} um: mean 3, population std sqrt(2) (Eq. 4 divides by N), skew 0,
  // type-7 percentiles d10 = 1.4, d50 = 3, d90 = 4.6.
  const std::vector<double> d{3 * um, 1 * um, 5 * um, 2 * um, 4 * um};
  const SizeStats s = sample_stats(d);
  EXPECT_EQ(s.count, 5U);
  EXPECT_NEAR(s.mean_m, 3 * um, 1e-18);
  EXPECT_NEAR(s.std_m, std::sqrt(2.0) * um, 1e-18);
  EXPECT_NEAR(s.skewness, 0.0, 1e-12);
  EXPECT_NEAR(s.d10_m, 1.4 * um, 1e-18);
  EXPECT_NEAR(s.d50_m, 3 * um, 1e-18);
  EXPECT_NEAR(s.d90_m, 4.6 * um, 1e-18);
  EXPECT_EQ(s.min_m, 1 * um);
  EXPECT_EQ(s.max_m, 5 * um);
  // Eq. 7: ln d = {0, 2} -> mean 1, std 1 -> sigma_g = e.
  const std::vector<double> two{1 * um, std::exp(2.0) * um};
  EXPECT_NEAR(geometric_std(two), std::exp(1.0), 1e-14);
}

TEST(PsdStats, BadSamplesAreRejected) {
  EXPECT_THROW((void)sample_stats(std::vector<double>{}), InputError);
  try {
    (void)geometric_std(std::vector<double>{1e-6, -2e-6});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "diameters[1]");
  }
  EXPECT_THROW((void)sample_stats(std::vector<double>{1e-6, std::numeric_limits<double>::quiet_NaN()}), InputError);
}

}  // namespace
}  // namespace rigtwin::model
