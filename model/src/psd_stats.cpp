// Moments and percentiles of a (truncated) size distribution, and statistics of a sample
// (seed paper Eq. 4, 7).
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "input_checks.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/gauss_legendre.hpp"
#include "rigtwin/model/psd.hpp"

namespace rigtwin::model {

namespace {

constexpr std::size_t cGaussPoints = 20;

// Integral of f over [a, b] split into `panels` equal panels, 20-point Gauss-Legendre on each.
double integrate(const std::function<double(double)>& f, double a, double b, std::size_t panels) {
  const auto& gl = gauss_legendre<cGaussPoints>();
  const double h = (b - a) / static_cast<double>(panels);
  double sum = 0.0;
  for (std::size_t p = 0; p < panels; ++p) {
    const double mid = a + (static_cast<double>(p) + 0.5) * h;
    for (std::size_t i = 0; i < cGaussPoints; ++i) sum += gl.weight[i] * f(mid + 0.5 * h * gl.node[i]);
  }
  return 0.5 * h * sum;
}

// Expectation E[g(d)] under the truncated distribution. Gaussian and log-normal are integrated in
// the standard normal variable z (d = mean + sigma z, or d = d_g exp(z ln sigma_g)), where the
// integrand is smooth on panels of 0.25 whatever the truncation; the measured table is
// integrated segment by segment, where its density is constant, so the rule is exact for the
// polynomial moments.
double expectation(const SizeDistribution& dist, const std::function<double(double)>& g) {
  constexpr double cZLimit = 40.0;  // Phi(-40) ~ 1e-350: nothing beyond
  const auto over_z = [&](double z_lo, double z_hi, const std::function<double(double)>& d_of_z) {
    z_lo = std::max(z_lo, -cZLimit);
    z_hi = std::min(z_hi, cZLimit);
    const auto panels = static_cast<std::size_t>(std::ceil((z_hi - z_lo) / 0.25)) + 1;
    const auto phi = [](double z) { return std::exp(-0.5 * z * z); };
    const double norm = integrate(phi, z_lo, z_hi, panels);
    return integrate([&](double z) { return g(d_of_z(z)) * phi(z); }, z_lo, z_hi, panels) / norm;
  };
  const auto& kind = dist.kind();
  if (const auto* k = std::get_if<MonoSize>(&kind)) return g(k->diameter_m);
  if (const auto* k = std::get_if<GaussianSize>(&kind)) {
    return over_z((dist.min_m() - k->mean_m) / k->std_m, (dist.max_m() - k->mean_m) / k->std_m,
                  [k](double z) { return k->mean_m + k->std_m * z; });
  }
  if (const auto* k = std::get_if<LogNormalSize>(&kind)) {
    const double s = std::log(k->geometric_std);
    const double z_lo = dist.min_m() > 0.0 ? std::log(dist.min_m() / k->geometric_mean_m) / s : -cZLimit;
    return over_z(z_lo, std::log(dist.max_m() / k->geometric_mean_m) / s,
                  [k, s](double z) { return k->geometric_mean_m * std::exp(s * z); });
  }
  const auto& m = std::get<MeasuredSize>(kind);
  double sum = 0.0;
  double mass = 0.0;
  for (std::size_t j = 1; j < m.diameter_m.size(); ++j) {
    const double a = std::max(m.diameter_m[j - 1], dist.min_m());
    const double b = std::min(m.diameter_m[j], dist.max_m());
    if (!(b > a)) continue;
    const double density = (m.cumulative_percent[j] - m.cumulative_percent[j - 1]) /
                           (m.diameter_m[j] - m.diameter_m[j - 1]);
    if (density == 0.0) continue;
    sum += density * integrate(g, a, b, 1);
    mass += density * (b - a);
  }
  return sum / mass;
}

}  // namespace

SizeStats SizeDistribution::stats() const {
  SizeStats s;
  s.count = 0;
  s.mean_m = expectation(*this, [](double d) { return d; });
  const double mu = s.mean_m;
  // Central moments directly (two passes), not E[d^2] - mu^2, to avoid cancellation.
  const double m2 = expectation(*this, [mu](double d) { return (d - mu) * (d - mu); });
  const double m3 = expectation(*this, [mu](double d) { return (d - mu) * (d - mu) * (d - mu); });
  s.std_m = std::sqrt(std::max(0.0, m2));
  s.skewness = m2 > 0.0 ? m3 / (m2 * s.std_m) : 0.0;
  s.d10_m = quantile(0.10);
  s.d50_m = quantile(0.50);
  s.d90_m = quantile(0.90);
  s.min_m = mMin_m;
  s.max_m = mMax_m;
  return s;
}

namespace {

void check_sample(std::span<const double> d) {
  if (d.empty()) throw InputError("diameters", "expected at least 1 diameter, got 0");
  for (std::size_t i = 0; i < d.size(); ++i) detail::require_positive(d[i], detail::indexed("diameters", i));
}

// Linear interpolation between order statistics at position p (n - 1) (Hyndman & Fan type 7).
double sorted_percentile(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double w = pos - static_cast<double>(lo);
  return sorted[lo] + w * (sorted[hi] - sorted[lo]);
}

}  // namespace

SizeStats sample_stats(std::span<const double> diameters_m) {
  check_sample(diameters_m);
  const double n = static_cast<double>(diameters_m.size());
  SizeStats s;
  s.count = diameters_m.size();
  double sum = 0.0;
  for (double d : diameters_m) sum += d;
  s.mean_m = sum / n;
  double m2 = 0.0;
  double m3 = 0.0;
  for (double d : diameters_m) {
    const double r = d - s.mean_m;
    m2 += r * r;
    m3 += r * r * r;
  }
  m2 /= n;  // Eq. 4 divides by N: the population form
  m3 /= n;
  s.std_m = std::sqrt(m2);
  s.skewness = m2 > 0.0 ? m3 / (m2 * s.std_m) : 0.0;
  std::vector<double> sorted(diameters_m.begin(), diameters_m.end());
  std::sort(sorted.begin(), sorted.end());
  s.d10_m = sorted_percentile(sorted, 0.10);
  s.d50_m = sorted_percentile(sorted, 0.50);
  s.d90_m = sorted_percentile(sorted, 0.90);
  s.min_m = sorted.front();
  s.max_m = sorted.back();
  return s;
}

// Eq. 7: ln sigma_g = sqrt(sum (ln d_i - ln d_g)^2 / N), with ln d_g the mean of ln d. The
// paper writes ln(d-bar_p), the arithmetic mean, which is not the log-normal's centre.
double geometric_std(std::span<const double> diameters_m) {
  check_sample(diameters_m);
  const double n = static_cast<double>(diameters_m.size());
  double mean_ln = 0.0;
  for (double d : diameters_m) mean_ln += std::log(d);
  mean_ln /= n;
  double ss = 0.0;
  for (double d : diameters_m) ss += (std::log(d) - mean_ln) * (std::log(d) - mean_ln);
  return std::exp(std::sqrt(ss / n));
}

}  // namespace rigtwin::model
