// The series drive: an axis' measured displacement, filled, filtered and replayed (see drive.hpp).
#include "rigtwin/twin/drive.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/lowpass.hpp"

namespace rigtwin::twin {
namespace {

/// A cut-off that would lie above this fraction of the sampling rate is lowered to it: the
/// bilinear transform squeezes the response near Nyquist, and above it nothing is left to remove.
constexpr double cMaxCutoffOfRate = 0.4;

/// The steady window's finite samples on a uniform grid (drive.hpp step 1 and 2).
struct UniformRecord {
  double t0_s = 0.0;
  double dt_s = 0.0;
  std::vector<double> y_m;
  [[nodiscard]] double end_s() const { return t0_s + dt_s * static_cast<double>(y_m.size() - 1); }
  /// Cubic convolution (Catmull-Rom, Keys, IEEE Trans. ASSP 29, 1153 (1981), a = -1/2), clamped
  /// to the record. Linear interpolation would shrink a component of frequency f by about
  /// (pi f dt)^2 / 3 (0.13 % at 40 Hz sampled at 2 kHz); the cubic is third-order accurate.
  [[nodiscard]] double at(double t) const {
    const std::size_t n = y_m.size();
    const double x = std::clamp((t - t0_s) / dt_s, 0.0, static_cast<double>(n - 1));
    const auto i = std::min(static_cast<std::size_t>(x), n - 2);
    const double w = x - static_cast<double>(i);
    const double p0 = y_m[i > 0 ? i - 1 : 0], p1 = y_m[i], p2 = y_m[i + 1], p3 = y_m[std::min(i + 2, n - 1)];
    return p1 + 0.5 * w * (p2 - p0 + w * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + w * (3.0 * (p1 - p2) + p3 - p0)));
  }
};

UniformRecord uniform_record(const MeasuredTrace& tr, const TwinAxis& fit) {
  const double f = fit.frequency_hz;
  auto sine = [&](double t) { return fit.amplitude_m * std::sin(2.0 * std::numbers::pi * f * t + fit.phase_rad); };
  std::vector<double> tt, yy, steps;
  double last_t = std::nan("");
  for (std::size_t i = 0; i < tr.t_s.size(); ++i) {
    const double t = tr.t_s[i];
    if (!(t >= tr.steady_start_s && t <= tr.steady_end_s)) continue;
    if (std::isfinite(last_t) && t > last_t) steps.push_back(t - last_t);
    last_t = t;
    if (!std::isfinite(tr.y_m[i])) continue;  // missing: filled below
    tt.push_back(t);
    yy.push_back(tr.y_m[i]);
  }
  if (tt.size() < 16 || steps.empty()) {
    throw TwinError(Subject::drive, fmt::format("channel {}: the steady window [{:.4g}, {:.4g}] s holds {} measured "
                                                "samples, too few to replay",
                                                tr.channel, tr.steady_start_s, tr.steady_end_s, tt.size()));
  }
  // The sampling interval: the median step (a gap or a late tick does not move it).
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double dt = steps[steps.size() / 2];
  const double max_gap_s = cMaxGapPeriods / f;
  for (std::size_t j = 0; j + 1 < tt.size(); ++j) {
    const double missing_s = tt[j + 1] - tt[j] - dt;  // the time without a measured sample
    if (missing_s > max_gap_s + 1e-9 * dt) {
      throw TwinError(Subject::drive,
                      fmt::format("channel {}: no sample for {:.3g} ms after t = {:.4f} s (about {} missing) in the "
                                  "steady window; the series drive fills gaps of up to {:g} period ({:.3g} ms at "
                                  "{:.4g} Hz): record the run again, or drive with the fitted sine",
                                  tr.channel, missing_s * 1e3, tt[j], std::llround(missing_s / dt), cMaxGapPeriods,
                                  max_gap_s * 1e3, f));
    }
  }
  UniformRecord u;
  u.t0_s = tt.front();
  u.dt_s = dt;
  const auto n = static_cast<std::size_t>(std::floor((tt.back() - tt.front()) / dt + 1e-6)) + 1;
  u.y_m.reserve(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = u.t0_s + static_cast<double>(k) * dt;
    while (j + 2 < tt.size() && tt[j + 1] <= t) ++j;
    if (std::abs(t - tt[j]) <= 1e-6 * dt) {
      u.y_m.push_back(yy[j]);
      continue;
    }
    // Between two measured samples: the fitted sine plus its residual interpolated linearly
    // (on an ordinary step this is linear interpolation of y; across a gap the fundamental stays).
    const double w = std::clamp((t - tt[j]) / (tt[j + 1] - tt[j]), 0.0, 1.0);
    const double r = (1.0 - w) * (yy[j] - sine(tt[j])) + w * (yy[j + 1] - sine(tt[j + 1]));
    u.y_m.push_back(sine(t) + r);
  }
  return u;
}

/// The mean of y over [a, b] by the midpoint rule on 256 points per period (whole periods of a
/// periodic signal: its offset, free of any harmonic below 128 f).
double mean_over(const UniformRecord& y, double a, double b, double f) {
  const auto n = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(256.0 * (b - a) * f)));
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += y.at(a + (static_cast<double>(i) + 0.5) * (b - a) / static_cast<double>(n));
  return sum / static_cast<double>(n);
}

}  // namespace

const char* to_string(Drive d) noexcept { return d == Drive::series ? "series" : "sine"; }

Drive drive_from_string(const std::string& s) {
  if (s == "sine") return Drive::sine;
  if (s == "series") return Drive::series;
  throw TwinError(Subject::drive, fmt::format("expected sine (the fitted A, f, phi) or series (the measured "
                                              "displacement), got '{}'",
                                              s));
}

TwinMotionSamples series_motion_samples(const MeasuredTrace& tr, const TwinAxis& fit, double length_s, double ramp_s,
                                        double lowpass_harmonics) {
  const double f = fit.frequency_hz;
  if (!(f > 0.0) || !std::isfinite(f) || !(length_s > 0.0) || !std::isfinite(length_s)) {
    throw TwinError(Subject::vibration, fmt::format("axis {}: a sampled motion needs a frequency > 0 and a finite "
                                                    "length, got {} Hz over {} s",
                                                    fit.axis, f, length_s));
  }
  if (!(lowpass_harmonics >= 1.0) || !std::isfinite(lowpass_harmonics)) {
    throw TwinError(Subject::drive, fmt::format("the low-pass cut-off must keep the fundamental (>= 1 f), got {:g} f",
                                                lowpass_harmonics));
  }
  if (tr.t_s.size() != tr.y_m.size()) {
    throw TwinError(Subject::drive, fmt::format("channel {}: {} sample times but {} samples", tr.channel,
                                                tr.t_s.size(), tr.y_m.size()));
  }
  const double period = 1.0 / f;
  UniformRecord y = uniform_record(tr, fit);
  // Mean removed before filtering (the filter's padding then starts near 0), then the filter.
  double mean = 0.0;
  for (const double v : y.y_m) mean += v;
  mean /= static_cast<double>(y.y_m.size());
  for (double& v : y.y_m) v -= mean;
  const double fs = 1.0 / y.dt_s;
  y.y_m = zero_phase_lowpass(y.y_m, fs, std::min(lowpass_harmonics * f, cMaxCutoffOfRate * fs));

  // The stretch: from a whole number of periods, at least half a period into the record.
  const double first = std::ceil((y.t0_s + 0.5 * period) * f - 1e-9) * period;
  const double avail_s = y.end_s() - 0.5 * period - first;
  const bool repeat = avail_s < length_s;
  double stretch_s = 0.0;  // the repeated stretch: whole periods
  if (repeat) {
    const double periods = std::floor((avail_s - period) * f + 1e-9);  // one period kept for the cross-fade
    if (periods < 2.0) {
      throw TwinError(Subject::drive,
                      fmt::format("channel {}: the steady window [{:.4g}, {:.4g}] s leaves {:.3g} s to replay, fewer "
                                  "than 3 periods at {:.4g} Hz (2 to repeat and 1 to cross-fade); record a longer "
                                  "run, or drive with the fitted sine",
                                  tr.channel, tr.steady_start_s, tr.steady_end_s, std::max(0.0, avail_s), f));
    }
    stretch_s = periods * period;
  }
  const double whole_s = repeat ? stretch_s : std::max(1.0, std::floor(length_s * f)) * period;
  const double offset = mean_over(y, first, std::min(first + whole_s, y.end_s()), f);
  auto source = [&](double t) {
    if (!repeat) return y.at(first + t) - offset;
    const double k = std::floor(t / stretch_s);
    const double u = t - k * stretch_s;
    if (k >= 1.0 && u < period) {
      // The seam: the stretch's continuation fades into its start (C1 weight).
      const double c = 0.5 * (1.0 - std::cos(std::numbers::pi * u / period));
      return (1.0 - c) * y.at(first + stretch_s + u) + c * y.at(first + u) - offset;
    }
    return y.at(first + u) - offset;
  };

  TwinMotionSamples m;
  const double per_period = std::max(64.0, std::ceil(32.0 * lowpass_harmonics));
  const double step = period / per_period;
  const auto n = static_cast<std::size_t>(std::ceil(length_s / step));
  for (std::size_t i = 0; i <= n; ++i) {
    double t = std::min(length_s, static_cast<double>(i) * step);
    if (length_s - t < 1e-3 * step) t = length_s;  // as twin_motion_samples: the end is the end
    if (!m.times_s.empty() && !(t > m.times_s.back())) continue;
    m.times_s.push_back(t);
    m.displacement_m.push_back(twin_envelope(t, length_s, ramp_s) * source(t));
  }
  m.displacement_m.back() = 0.0;
  return m;
}

}  // namespace rigtwin::twin
