#include "rigtwin/daq/cramer_rao.hpp"

#include <cmath>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

SineCramerRaoBound sine_cramer_rao_bound(std::size_t sample_count, double sample_rate_hz,
                                         double amplitude, double noise_sigma) {
  if (sample_count < 4) {
    throw InputError("sample_count", "need at least 4 samples, got " + std::to_string(sample_count));
  }
  for (const auto& [name, v] : {std::pair{"sample_rate_hz", sample_rate_hz},
                                std::pair{"amplitude", amplitude}, std::pair{"noise_sigma", noise_sigma}}) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw InputError(name, "must be finite and > 0, got " + std::to_string(v));
    }
  }
  const double n = static_cast<double>(sample_count);
  const double sigma2 = noise_sigma * noise_sigma;
  const double eta = amplitude * amplitude / (2.0 * sigma2);
  const double two_pi = 2.0 * model::kPi;
  SineCramerRaoBound b;
  b.amplitude_std = std::sqrt(2.0 * sigma2 / n);
  b.frequency_std_hz = std::sqrt(12.0 * sample_rate_hz * sample_rate_hz /
                                 (two_pi * two_pi * eta * n * (n * n - 1.0)));
  b.phase_std_rad = std::sqrt(2.0 * (2.0 * n - 1.0) / (eta * n * (n + 1.0)));
  b.offset_std = std::sqrt(sigma2 / n);
  return b;
}

}  // namespace rigtwin::daq
