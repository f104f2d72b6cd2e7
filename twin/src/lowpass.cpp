// The zero-phase Butterworth low-pass (see lowpass.hpp).
#include "rigtwin/twin/lowpass.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "rigtwin/twin/error.hpp"

namespace rigtwin::twin {
namespace {


/// One second-order section, transposed direct form II.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

/// The 4th-order Butterworth low-pass as two sections: the analog prototype's pole pairs have
/// Q = 1 / (2 cos(pi / 8)) and 1 / (2 cos(3 pi / 8)); bilinear transform with K = tan(pi fc / fs)
/// (pre-warped, so the -3 dB point of one pass is at fc exactly; R. Bristow-Johnson's cookbook).
std::array<Biquad, 2> butterworth4(double fs, double fc) {
  const double k = std::tan(std::numbers::pi * fc / fs);
  std::array<Biquad, 2> s;
  const std::array<double, 2> q{1.0 / (2.0 * std::cos(std::numbers::pi / 8.0)), 1.0 / (2.0 * std::cos(3.0 * std::numbers::pi / 8.0))};
  for (std::size_t i = 0; i < 2; ++i) {
    const double norm = 1.0 / (1.0 + k / q[i] + k * k);
    s[i].b0 = k * k * norm;
    s[i].b1 = 2.0 * s[i].b0;
    s[i].b2 = s[i].b0;
    s[i].a1 = 2.0 * (k * k - 1.0) * norm;
    s[i].a2 = (1.0 - k / q[i] + k * k) * norm;
  }
  return s;
}

/// Runs the sections over x in place, each started in its steady state for a constant input
/// x[0] (unit DC gain: z2 = (b2 - a2) x0, z1 = (b1 - a1) x0 + z2), as SciPy's lfilter_zi.
void run_sections(const std::array<Biquad, 2>& sections, std::vector<double>& x) {
  for (const Biquad& s : sections) {
    const double x0 = x.front();
    double z2 = (s.b2 - s.a2) * x0;
    double z1 = (s.b1 - s.a1) * x0 + z2;
    for (double& v : x) {
      const double in = v;
      const double out = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * out + z2;
      z2 = s.b2 * in - s.a2 * out;
      v = out;
    }
  }
}

}  // namespace

double zero_phase_lowpass_gain(double f, double fs, double fc) {
  const double r = std::tan(std::numbers::pi * f / fs) / std::tan(std::numbers::pi * fc / fs);
  return 1.0 / (1.0 + std::pow(r, 8));
}

std::vector<double> zero_phase_lowpass(std::span<const double> y, double fs, double fc) {
  if (!(fs > 0.0) || !std::isfinite(fs) || !(fc > 0.0) || !(fc < 0.5 * fs)) {
    throw TwinError(Subject::vibration, fmt::format("low-pass: the cut-off must lie between 0 and half the sampling "
                                                    "rate, got {:g} Hz at {:g} Hz",
                                                    fc, fs));
  }
  if (std::any_of(y.begin(), y.end(), [](double v) { return !std::isfinite(v); })) {
    throw TwinError(Subject::vibration, "low-pass: the record holds a missing sample (fill the gaps first)");
  }
  const std::size_t n = y.size();
  if (n < 2) return {y.begin(), y.end()};
  // Padding: four periods of the cut-off (the sections' impulse response has decayed to < 1e-3
  // by then) or the whole record, whichever is shorter.
  const std::size_t pad = std::min(n - 1, static_cast<std::size_t>(std::ceil(4.0 * fs / fc)));
  std::vector<double> x;
  x.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) x.push_back(2.0 * y[0] - y[i]);
  x.insert(x.end(), y.begin(), y.end());
  for (std::size_t i = 1; i <= pad; ++i) x.push_back(2.0 * y[n - 1] - y[n - 1 - i]);
  const std::array<Biquad, 2> sections = butterworth4(fs, fc);
  run_sections(sections, x);
  std::reverse(x.begin(), x.end());
  run_sections(sections, x);
  std::reverse(x.begin(), x.end());
  return {x.begin() + static_cast<std::ptrdiff_t>(pad), x.begin() + static_cast<std::ptrdiff_t>(pad + n)};
}

}  // namespace rigtwin::twin
