// See acceleration.hpp.
#include "rigtwin/daq/acceleration.hpp"

#include <algorithm>
#include <cmath>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

SineFitResult displacement_from_acceleration(const SineFitResult& a) {
  SineFitResult x = a;
  const double w = 2.0 * model::kPi * a.frequency_hz;
  const double w2 = w * w;
  if (!(w > 0.0)) return x;
  x.amplitude_m = a.amplitude_m / w2;
  const double u_w = 2.0 * model::kPi * a.frequency_u_hz;
  x.amplitude_u_m = std::hypot(a.amplitude_u_m / w2, 2.0 * a.amplitude_m * u_w / (w2 * w));
  double phase = a.phase_rad + model::kPi;  // x = -a / w^2
  if (phase > model::kPi) phase -= 2.0 * model::kPi;
  x.phase_rad = phase;
  x.offset_m = 0.0;  // a displacement offset is not observable in acceleration
  x.offset_u_m = 0.0;
  x.residual_rms_m = a.residual_rms_m / w2;
  return x;
}

ChannelSummary summarize_channel(std::span<const double> values) {
  ChannelSummary s;
  double sum = 0.0;
  for (const double v : values) {
    if (!std::isfinite(v)) {
      ++s.missing;
      continue;
    }
    if (s.samples == 0) s.min = s.max = v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
    sum += v;
    ++s.samples;
  }
  if (s.samples == 0) return s;
  s.mean = sum / static_cast<double>(s.samples);
  double ss = 0.0;
  for (const double v : values)
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  s.sd = s.samples > 1 ? std::sqrt(ss / static_cast<double>(s.samples - 1)) : 0.0;
  return s;
}

}  // namespace rigtwin::daq
