#pragma once
// Particle size distributions (seed paper Eq. 3-7), by number, in particle *diameter* (m).
//  - mono-size;
//  - Gaussian, Eq. 3 with the 1/sigma the paper drops: p(d) = exp(-(d-mean)^2/(2 sigma^2)) /
//    (sqrt(2 pi) sigma);
//  - log-normal, Eq. 6-7: q(d) = exp(-(ln d - ln d_g)^2 / (2 ln^2 sigma_g)) /
//    (sqrt(2 pi) d ln sigma_g) (density in d; the paper's form is the density in ln d);
//  - a measured table: size -> cumulative % passing, as laser diffraction reports it,
//    interpolated linearly in the CDF.
// Every distribution can be truncated to [min, max] (renormalised). Sampling is by inverse CDF
// from a seeded 64-bit Mersenne Twister, so a seed gives the same sizes on every platform.
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace rigtwin::model {

struct MonoSize { double diameter_m = 0.0; };
struct GaussianSize { double mean_m = 0.0; double std_m = 0.0; };
struct LogNormalSize { double geometric_mean_m = 0.0; double geometric_std = 1.0; };  ///< d_g, sigma_g (> 1)
struct MeasuredSize {
  std::vector<double> diameter_m;          ///< strictly increasing
  std::vector<double> cumulative_percent;  ///< non-decreasing, 0 at the first, 100 at the last
};

/// Summary statistics of a distribution or of a sample (number-weighted, diameters in m).
struct SizeStats {
  std::size_t count = 0;  ///< 0 for an analytic distribution
  double mean_m = 0.0;
  double std_m = 0.0;     ///< population standard deviation (Eq. 4)
  double skewness = 0.0;  ///< third standardised moment
  double d10_m = 0.0, d50_m = 0.0, d90_m = 0.0;
  double min_m = 0.0, max_m = 0.0;
};

class SizeDistribution {
 public:
  using Kind = std::variant<MonoSize, GaussianSize, LogNormalSize, MeasuredSize>;

  /// Validates parameters (throws rigtwin::InputError naming the field). Truncation bounds
  /// default to the support (Gaussian: mean +- 3 sigma, clipped at > 0; log-normal: d_g
  /// sigma_g^{+-3}; measured: the table's ends).
  explicit SizeDistribution(Kind kind, double min_m = 0.0, double max_m = 0.0);

  static SizeDistribution mono(double diameter_m);
  static SizeDistribution gaussian(double mean_m, double std_m, double cut_sigmas = 3.0);
  static SizeDistribution lognormal(double geometric_mean_m, double geometric_std,
                                    double cut_sigmas = 3.0);
  static SizeDistribution measured(std::vector<double> diameter_m,
                                   std::vector<double> cumulative_percent);

  [[nodiscard]] const Kind& kind() const noexcept { return mKind; }
  [[nodiscard]] std::string name() const;  ///< "mono", "gaussian", "lognormal", "measured"
  [[nodiscard]] double min_m() const noexcept { return mMin_m; }
  [[nodiscard]] double max_m() const noexcept { return mMax_m; }

  /// Per metre, truncated and renormalised; for mono-size +inf at the diameter, 0 elsewhere.
  [[nodiscard]] double pdf(double d_m) const;
  [[nodiscard]] double cdf(double d_m) const;       ///< in [0, 1]
  [[nodiscard]] double quantile(double p) const;    ///< inverse of cdf, p in [0, 1]
  /// Analytic (or numerically integrated) moments and percentiles of the truncated distribution.
  [[nodiscard]] SizeStats stats() const;
  /// `count` diameters (m), reproducible for a seed: quantile(uniform_from_bits(x)) for the
  /// successive outputs x of std::mt19937_64(seed) (which the C++ standard fixes bit for bit).
  [[nodiscard]] std::vector<double> sample(std::size_t count, std::uint64_t seed) const;

 private:
  [[nodiscard]] double quantile_unchecked(double p) const;

  Kind mKind;
  double mMin_m = 0.0;
  double mMax_m = 0.0;
  double mCdfLo = 0.0;  ///< untruncated CDF at mMin_m
  double mCdfHi = 1.0;  ///< untruncated CDF at mMax_m
};

/// Standard normal CDF Phi(z) = erfc(-z / sqrt 2) / 2 (accurate in the lower tail).
[[nodiscard]] double standard_normal_cdf(double z) noexcept;
/// Phi^-1(p) for p in (0, 1): Acklam's rational approximation refined by one Halley step on
/// erfc, relative error ~1e-15; -inf / +inf at p = 0 / 1, NaN outside [0, 1].
[[nodiscard]] double standard_normal_quantile(double p) noexcept;
/// A double uniform on the open interval (0, 1) from the top 53 bits of a 64-bit word:
/// ((bits >> 11) + 0.5) 2^-53. Defined here (not std::uniform_real_distribution, whose algorithm
/// the standard leaves open) so a seed gives the same diameters with every standard library.
[[nodiscard]] double uniform_from_bits(std::uint64_t bits) noexcept;

/// Statistics of a sample of diameters (Eq. 4 for sigma; d10/d50/d90 by linear interpolation
/// of the sorted sample). Throws InputError on an empty sample.
[[nodiscard]] SizeStats sample_stats(std::span<const double> diameters_m);

/// Geometric standard deviation of a sample (Eq. 7): exp of the std of ln d.
[[nodiscard]] double geometric_std(std::span<const double> diameters_m);

}  // namespace rigtwin::model
