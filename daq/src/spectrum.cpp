#include "rigtwin/daq/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <unsupported/Eigen/FFT>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

namespace {

constexpr const char* kWhere = "spectrum";

bool finite_pair(double t, double y) noexcept { return std::isfinite(t) && std::isfinite(y); }

/// Removes the least-squares line a + b i (a drifting sensor or a start-up offset would
/// otherwise leak into the lowest bins and could win the peak search).
void remove_linear_trend(std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  const double mid = 0.5 * (n - 1.0);
  double sum_y = 0.0, sum_xy = 0.0, sum_xx = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double x = static_cast<double>(i) - mid;
    sum_y += v[i];
    sum_xy += x * v[i];
    sum_xx += x * x;
  }
  const double mean = sum_y / n;
  const double slope = sum_xx > 0.0 ? sum_xy / sum_xx : 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] -= mean + slope * (static_cast<double>(i) - mid);
  }
}

}  // namespace

std::size_t fast_fft_size(std::size_t limit) noexcept {
  std::size_t best = 4;
  for (std::size_t p2 = 4; p2 <= limit; p2 *= 2) {
    for (std::size_t p3 = p2; p3 <= limit; p3 *= 3) {
      for (std::size_t p5 = p3; p5 <= limit; p5 *= 5) best = std::max(best, p5);
    }
  }
  return best;
}

UniformSeries make_uniform(std::span<const double> t_s, std::span<const double> y) {
  if (t_s.size() != y.size()) {
    throw InputError(kWhere, "time and value arrays differ in length (" + std::to_string(t_s.size()) +
                                 " vs " + std::to_string(y.size()) + ")");
  }
  std::vector<std::size_t> idx;
  idx.reserve(t_s.size());
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (finite_pair(t_s[i], y[i])) idx.push_back(i);
  }
  if (idx.size() < 4) {
    throw InputError(kWhere, "need at least 4 finite samples, got " + std::to_string(idx.size()));
  }
  std::vector<double> dts;
  dts.reserve(idx.size() - 1);
  for (std::size_t k = 1; k < idx.size(); ++k) {
    const double dt = t_s[idx[k]] - t_s[idx[k - 1]];
    if (!(dt > 0.0)) {
      throw InputError(kWhere, "time stamps must increase; t[" + std::to_string(idx[k]) + "] = " +
                                   std::to_string(t_s[idx[k]]) + " s after " +
                                   std::to_string(t_s[idx[k - 1]]) + " s");
    }
    dts.push_back(dt);
  }
  std::vector<double> sorted = dts;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double dt = sorted[sorted.size() / 2];
  const bool uniform = idx.size() == t_s.size() &&
                       std::all_of(dts.begin(), dts.end(),
                                   [dt](double d) { return std::abs(d - dt) <= 1e-6 * dt; });
  UniformSeries out;
  out.t0_s = t_s[idx.front()];
  out.dt_s = dt;
  if (uniform) {
    out.values.assign(y.begin(), y.end());
    return out;
  }
  // Linear interpolation of the finite samples onto t0 + i dt.
  out.resampled = true;
  const double span = t_s[idx.back()] - out.t0_s;
  const auto n = static_cast<std::size_t>(std::floor(span / dt + 1e-9)) + 1;
  out.values.resize(n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = out.t0_s + static_cast<double>(i) * dt;
    while (k + 2 < idx.size() && t_s[idx[k + 1]] < t) ++k;
    const double ta = t_s[idx[k]], tb = t_s[idx[k + 1]];
    const double w = std::clamp((t - ta) / (tb - ta), 0.0, 1.0);
    out.values[i] = (1.0 - w) * y[idx[k]] + w * y[idx[k + 1]];
  }
  return out;
}

SpectralPeak estimate_spectral_peak(std::span<const double> t_s, std::span<const double> y) {
  return estimate_spectral_peak(make_uniform(t_s, y));
}

namespace {
SpectralPeak hann_peak(const UniformSeries& series);
}  // namespace

SpectralPeak estimate_spectral_peak(const UniformSeries& series) {
  // Long records: the full-resolution FFT of 10^5..10^6 points costs tens of ms and almost all
  // of it is spent far above the line. A coarse FFT of 2^14 samples from the middle (where a
  // motor run is most likely steady) finds the line to ~fs/2^14; the record is then averaged in
  // blocks of D samples (Nyquist kept at >= 8x the coarse line) and the decimated full-length
  // record gives the full 1/T resolution. Block means shift no frequency; they attenuate the
  // line by sinc(f D dt) <= 1 %, corrected below.
  constexpr std::size_t kCoarse = 16384;
  if (series.values.size() > 4 * kCoarse) {
    UniformSeries mid;
    mid.dt_s = series.dt_s;
    const std::size_t start = (series.values.size() - kCoarse) / 2;
    mid.values.assign(series.values.begin() + static_cast<std::ptrdiff_t>(start),
                      series.values.begin() + static_cast<std::ptrdiff_t>(start + kCoarse));
    const SpectralPeak coarse = hann_peak(mid);
    const double d_real = 1.0 / (16.0 * coarse.frequency_hz * series.dt_s);
    const std::size_t d = d_real >= 2.0 && d_real < 1e6 ? static_cast<std::size_t>(d_real) : 1;
    if (d >= 2 && series.values.size() / d >= 64) {
      UniformSeries dec;
      dec.dt_s = series.dt_s * static_cast<double>(d);
      dec.t0_s = series.t0_s + 0.5 * static_cast<double>(d - 1) * series.dt_s;
      dec.resampled = series.resampled;
      dec.values.resize(series.values.size() / d);
      for (std::size_t k = 0; k < dec.values.size(); ++k) {
        double sum = 0.0;
        for (std::size_t i = k * d; i < (k + 1) * d; ++i) sum += series.values[i];
        dec.values[k] = sum / static_cast<double>(d);
      }
      SpectralPeak p = hann_peak(dec);
      const double x = model::kPi * p.frequency_hz * series.dt_s * static_cast<double>(d);
      // Block mean of D samples: gain |sin(x)/(D sin(x/D))| at x = pi f D dt.
      const double gain = std::abs(std::sin(x) / (static_cast<double>(d) * std::sin(x / static_cast<double>(d))));
      if (gain > 0.0) p.amplitude /= gain;
      return p;
    }
  }
  return hann_peak(series);
}

namespace {
SpectralPeak hann_peak(const UniformSeries& series) {
  if (series.values.size() < 8 || !(series.dt_s > 0.0)) {
    throw InputError(kWhere, "need at least 8 uniformly spaced samples, got " +
                                 std::to_string(series.values.size()));
  }
  const std::size_t n = fast_fft_size(series.values.size());
  std::vector<double> x(series.values.begin(), series.values.begin() + static_cast<std::ptrdiff_t>(n));
  remove_linear_trend(x);
  // Periodic Hann window: its DFT is 1/2, -1/4, -1/4 at bins 0, +-1, which makes the
  // two-bin ratio below exact for a pure tone.
  const double two_pi = 2.0 * model::kPi;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] *= 0.5 - 0.5 * std::cos(two_pi * static_cast<double>(i) / static_cast<double>(n));
  }
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, x);

  std::size_t k = 1;
  double best = -1.0;
  for (std::size_t i = 1; i + 1 < n / 2; ++i) {
    const double m = std::norm(spec[i]);
    if (m > best) {
      best = m;
      k = i;
    }
  }
  const double mk = std::abs(spec[k]);
  const double ml = std::abs(spec[k - 1]);
  const double mr = std::abs(spec[k + 1]);
  double delta = 0.0;
  if (mk > 0.0) {
    // Grandke (1983): for the Hann window |X[k+1]|/|X[k]| = (1 + delta)/(2 - delta).
    const bool right = mr >= ml;
    const double alpha = (right ? mr : ml) / mk;
    delta = std::clamp((2.0 * alpha - 1.0) / (alpha + 1.0), 0.0, 0.5);
    if (!right) delta = -delta;
  }
  SpectralPeak p;
  p.fft_size = n;
  p.bin = k;
  p.bin_offset = delta;
  p.bin_width_hz = 1.0 / (static_cast<double>(n) * series.dt_s);
  p.frequency_hz = (static_cast<double>(k) + delta) * p.bin_width_hz;
  // |X[k]| = (A/2)(N/2)|W(delta)|, W(d) = sinc(d)/(1 - d^2) for the Hann window.
  const double sinc = delta == 0.0 ? 1.0 : std::sin(model::kPi * delta) / (model::kPi * delta);
  p.amplitude = 4.0 * mk / static_cast<double>(n) * (1.0 - delta * delta) / sinc;
  p.resampled = series.resampled;
  return p;
}
}  // namespace

}  // namespace rigtwin::daq
