// Particle size distributions (seed paper Eq. 3-7): validation, truncation, pdf/cdf/quantile and
// seeded sampling. Moments and sample statistics are in psd_stats.cpp.
#include "rigtwin/model/psd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "input_checks.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::model {

using detail::format_number;
using detail::indexed;
using detail::require_finite;
using detail::require_positive;

namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

constexpr double cSqrt2 = 1.41421356237309504880;
constexpr double cSqrt2Pi = 2.50662827463100050242;
constexpr double cInf = std::numeric_limits<double>::infinity();

void validate(const MonoSize& k) { require_positive(k.diameter_m, "diameter_m"); }

void validate(const GaussianSize& k) {
  require_positive(k.mean_m, "mean_m");
  require_positive(k.std_m, "std_m");
}

void validate(const LogNormalSize& k) {
  require_positive(k.geometric_mean_m, "geometric_mean_m");
  if (!std::isfinite(k.geometric_std) || !(k.geometric_std > 1.0)) {
    throw InputError("geometric_std", "expected a finite number > 1, got " + format_number(k.geometric_std));
  }
}

void validate(const MeasuredSize& k) {
  const auto n = k.diameter_m.size();
  if (n < 2) throw InputError("diameter_m", "expected at least 2 table rows, got " + std::to_string(n));
  if (k.cumulative_percent.size() != n) {
    throw InputError("cumulative_percent", "expected " + std::to_string(n) + " values (one per diameter), got " +
                                               std::to_string(k.cumulative_percent.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    require_positive(k.diameter_m[i], indexed("diameter_m", i));
    require_finite(k.cumulative_percent[i], indexed("cumulative_percent", i));
    if (i > 0 && !(k.diameter_m[i] > k.diameter_m[i - 1])) {
      throw InputError(indexed("diameter_m", i), "sizes must increase strictly, got " +
                                                     format_number(k.diameter_m[i]) + " after " +
                                                     format_number(k.diameter_m[i - 1]));
    }
    if (i > 0 && k.cumulative_percent[i] < k.cumulative_percent[i - 1]) {
      throw InputError(indexed("cumulative_percent", i),
                       "cumulative % passing must not decrease, got " + format_number(k.cumulative_percent[i]) +
                           " after " + format_number(k.cumulative_percent[i - 1]));
    }
  }
  constexpr double cTol = 1e-6;
  if (std::abs(k.cumulative_percent.front()) > cTol) {
    throw InputError("cumulative_percent[0]",
                     "the table must start at 0 % passing, got " + format_number(k.cumulative_percent.front()));
  }
  if (std::abs(k.cumulative_percent.back() - 100.0) > cTol) {
    throw InputError(indexed("cumulative_percent", n - 1),
                     "the table must end at 100 % passing, got " + format_number(k.cumulative_percent.back()));
  }
}

// Untruncated CDF, pdf and quantile of each kind.
double base_cdf(const SizeDistribution::Kind& kind, double d) {
  return std::visit(
      Overloaded{
          [d](const MonoSize& k) { return d >= k.diameter_m ? 1.0 : 0.0; },
          [d](const GaussianSize& k) { return standard_normal_cdf((d - k.mean_m) / k.std_m); },
          [d](const LogNormalSize& k) {
            if (d <= 0.0) return 0.0;
            return standard_normal_cdf(std::log(d / k.geometric_mean_m) / std::log(k.geometric_std));
          },
          [d](const MeasuredSize& k) {
            const auto& x = k.diameter_m;
            if (d <= x.front()) return 0.0;
            if (d >= x.back()) return 1.0;
            const auto j = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), d) - x.begin());
            const double w = (d - x[j - 1]) / (x[j] - x[j - 1]);
            const auto& c = k.cumulative_percent;
            return (c[j - 1] + w * (c[j] - c[j - 1])) / 100.0;
          },
      },
      kind);
}

double base_pdf(const SizeDistribution::Kind& kind, double d) {
  return std::visit(
      Overloaded{
          [d](const MonoSize& k) { return d == k.diameter_m ? cInf : 0.0; },
          // Eq. 3 with its normalisation 1/sigma restored: the paper's 1/sqrt(2 pi) alone does not
          // integrate to 1 (it has the dimension of a probability, not of a density per metre).
          [d](const GaussianSize& k) {
            const double z = (d - k.mean_m) / k.std_m;
            return std::exp(-0.5 * z * z) / (cSqrt2Pi * k.std_m);
          },
          // Eq. 6 is the density in ln d; the density in d carries the Jacobian 1/d.
          [d](const LogNormalSize& k) {
            if (d <= 0.0) return 0.0;
            const double s = std::log(k.geometric_std);
            const double z = std::log(d / k.geometric_mean_m) / s;
            return std::exp(-0.5 * z * z) / (cSqrt2Pi * s * d);
          },
          // Linear CDF between rows: a piecewise-constant density (right-continuous at rows).
          [d](const MeasuredSize& k) {
            const auto& x = k.diameter_m;
            if (d < x.front() || d >= x.back()) return 0.0;
            const auto j = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), d) - x.begin());
            const auto& c = k.cumulative_percent;
            return (c[j] - c[j - 1]) / 100.0 / (x[j] - x[j - 1]);
          },
      },
      kind);
}

// inf{d : base_cdf(d) >= p}, p in [0, 1].
double base_quantile(const SizeDistribution::Kind& kind, double p) {
  return std::visit(
      Overloaded{
          [](const MonoSize& k) { return k.diameter_m; },
          [p](const GaussianSize& k) { return k.mean_m + k.std_m * standard_normal_quantile(p); },
          [p](const LogNormalSize& k) {
            return k.geometric_mean_m * std::exp(std::log(k.geometric_std) * standard_normal_quantile(p));
          },
          [p](const MeasuredSize& k) {
            const auto& x = k.diameter_m;
            const auto& c = k.cumulative_percent;
            const double target = 100.0 * p;
            const auto j = static_cast<std::size_t>(std::lower_bound(c.begin(), c.end(), target) - c.begin());
            if (j == 0) return x.front();
            if (j >= c.size()) return x.back();
            // c[j - 1] < target <= c[j], so the segment is not flat.
            const double w = (target - c[j - 1]) / (c[j] - c[j - 1]);
            return x[j - 1] + w * (x[j] - x[j - 1]);
          },
      },
      kind);
}

}  // namespace

double standard_normal_cdf(double z) noexcept { return 0.5 * std::erfc(-z / cSqrt2); }

double standard_normal_quantile(double p) noexcept {
  if (!(p >= 0.0 && p <= 1.0)) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.0) return -cInf;
  if (p == 1.0) return cInf;
  // P. J. Acklam's rational approximation (relative error < 1.15e-9) ...
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double cLow = 0.02425;
  double x = 0.0;
  if (p < cLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - cLow) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // ... refined by one Halley step on f(x) = Phi(x) - p, which brings it to ~1e-15. In the upper
  // tail the residual is taken as (1 - p) - Phi(-x) so it does not cancel.
  // Phi(x) - p = (1 - p) - Phi(-x), and 1 - p is exact for p > 0.5 (Sterbenz).
  const double residual = (p > 0.5) ? (1.0 - p) - standard_normal_cdf(-x) : standard_normal_cdf(x) - p;
  const double u = residual * cSqrt2Pi * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double uniform_from_bits(std::uint64_t bits) noexcept {
  constexpr double cTwoPowMinus53 = 1.0 / 9007199254740992.0;
  return (static_cast<double>(bits >> 11) + 0.5) * cTwoPowMinus53;
}

SizeDistribution::SizeDistribution(Kind kind, double min_m, double max_m)
    : mKind(std::move(kind)), mMin_m(min_m), mMax_m(max_m) {
  std::visit([](const auto& k) { validate(k); }, mKind);
  if (const auto* mono = std::get_if<MonoSize>(&mKind)) {
    if (min_m == 0.0 && max_m == 0.0) {
      mMin_m = mMax_m = mono->diameter_m;
    } else if (!(min_m <= mono->diameter_m && mono->diameter_m <= max_m)) {
      throw InputError("min_m", "a mono-size truncation range must hold the diameter " +
                                    format_number(mono->diameter_m) + ", got [" + format_number(min_m) + ", " +
                                    format_number(max_m) + "]");
    }
    mCdfLo = 0.0;
    mCdfHi = 1.0;
    return;
  }
  if (min_m == 0.0 && max_m == 0.0) {
    // The documented default: the support (+-3 sigma), clipped at 0.
    mMin_m = std::visit(Overloaded{
                            [](const GaussianSize& k) { return std::max(0.0, k.mean_m - 3.0 * k.std_m); },
                            [](const LogNormalSize& k) { return k.geometric_mean_m / std::pow(k.geometric_std, 3.0); },
                            [](const MeasuredSize& k) { return k.diameter_m.front(); },
                            [](const MonoSize& k) { return k.diameter_m; },
                        },
                        mKind);
    mMax_m = std::visit(Overloaded{
                            [](const GaussianSize& k) { return k.mean_m + 3.0 * k.std_m; },
                            [](const LogNormalSize& k) { return k.geometric_mean_m * std::pow(k.geometric_std, 3.0); },
                            [](const MeasuredSize& k) { return k.diameter_m.back(); },
                            [](const MonoSize& k) { return k.diameter_m; },
                        },
                        mKind);
  } else {
    detail::require_non_negative(min_m, "min_m");
    require_positive(max_m, "max_m");
    if (!(max_m > min_m)) {
      throw InputError("max_m", "expected max_m > min_m = " + format_number(min_m) + ", got " + format_number(max_m));
    }
  }
  mCdfLo = base_cdf(mKind, mMin_m);
  mCdfHi = base_cdf(mKind, mMax_m);
  if (!(mCdfHi > mCdfLo)) {
    throw InputError("max_m", "the truncation range [" + format_number(mMin_m) + ", " + format_number(mMax_m) +
                                  "] m holds no probability");
  }
}

SizeDistribution SizeDistribution::mono(double diameter_m) { return SizeDistribution(MonoSize{diameter_m}); }

SizeDistribution SizeDistribution::gaussian(double mean_m, double std_m, double cut_sigmas) {
  const GaussianSize k{mean_m, std_m};
  validate(k);
  require_positive(cut_sigmas, "cut_sigmas");
  return SizeDistribution(k, std::max(0.0, mean_m - cut_sigmas * std_m), mean_m + cut_sigmas * std_m);
}

SizeDistribution SizeDistribution::lognormal(double geometric_mean_m, double geometric_std, double cut_sigmas) {
  const LogNormalSize k{geometric_mean_m, geometric_std};
  validate(k);
  require_positive(cut_sigmas, "cut_sigmas");
  const double f = std::pow(geometric_std, cut_sigmas);
  return SizeDistribution(k, geometric_mean_m / f, geometric_mean_m * f);
}

SizeDistribution SizeDistribution::measured(std::vector<double> diameter_m, std::vector<double> cumulative_percent) {
  return SizeDistribution(MeasuredSize{std::move(diameter_m), std::move(cumulative_percent)});
}

std::string SizeDistribution::name() const {
  return std::visit(Overloaded{
                        [](const MonoSize&) { return std::string("mono"); },
                        [](const GaussianSize&) { return std::string("gaussian"); },
                        [](const LogNormalSize&) { return std::string("lognormal"); },
                        [](const MeasuredSize&) { return std::string("measured"); },
                    },
                    mKind);
}

double SizeDistribution::pdf(double d_m) const {
  if (std::holds_alternative<MonoSize>(mKind)) return base_pdf(mKind, d_m);
  if (!(d_m >= mMin_m && d_m <= mMax_m)) return 0.0;
  return base_pdf(mKind, d_m) / (mCdfHi - mCdfLo);
}

double SizeDistribution::cdf(double d_m) const {
  if (std::isnan(d_m)) return std::numeric_limits<double>::quiet_NaN();
  if (std::holds_alternative<MonoSize>(mKind)) return base_cdf(mKind, d_m);
  if (d_m <= mMin_m) return 0.0;
  if (d_m >= mMax_m) return 1.0;
  return std::clamp((base_cdf(mKind, d_m) - mCdfLo) / (mCdfHi - mCdfLo), 0.0, 1.0);
}

double SizeDistribution::quantile(double p) const {
  if (!(p >= 0.0 && p <= 1.0)) {
    throw InputError("p", "expected a probability in [0, 1], got " + format_number(p));
  }
  return quantile_unchecked(p);
}

double SizeDistribution::quantile_unchecked(double p) const {
  if (std::holds_alternative<MonoSize>(mKind)) return mMin_m;
  if (p <= 0.0) return mMin_m;
  if (p >= 1.0) return mMax_m;
  // Truncation: map p into the untruncated CDF's window [F(min), F(max)], and clamp so rounding
  // cannot leave the range.
  const double d = base_quantile(mKind, mCdfLo + p * (mCdfHi - mCdfLo));
  return std::clamp(d, mMin_m, mMax_m);
}

std::vector<double> SizeDistribution::sample(std::size_t count, std::uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::vector<double> out(count);
  for (double& d : out) d = quantile_unchecked(uniform_from_bits(rng()));
  return out;
}

}  // namespace rigtwin::model
