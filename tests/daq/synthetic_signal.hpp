#pragma once
// Synthetic displacement records for the estimator tests: S = A sin(2 pi f t + phi) + C plus
// white Gaussian noise, with known parameters (the ground truth every test compares against).
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq::test {

struct SineTruth {
  double amplitude = 0.5e-3;  // m
  double frequency_hz = 48.7;
  double phase_rad = 0.7;
  double offset = 0.2e-3;     // m
};

struct Record {
  std::vector<double> t, y;
};

inline double sine_value(const SineTruth& s, double t) {
  return s.amplitude * std::sin(2.0 * model::kPi * s.frequency_hz * t + s.phase_rad) + s.offset;
}

/// Uniform samples at fs from t0 for `duration_s`, noise sigma, deterministic per seed.
inline Record make_record(const SineTruth& s, double fs_hz, double duration_s, double sigma,
                          unsigned seed, double t0_s = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Record r;
  const auto n = static_cast<std::size_t>(std::llround(duration_s * fs_hz));
  r.t.resize(n);
  r.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.t[i] = t0_s + static_cast<double>(i) / fs_hz;
    r.y[i] = sine_value(s, r.t[i]) + sigma * noise(rng);
  }
  return r;
}

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Angle difference wrapped into (-pi, pi].
inline double phase_diff(double a, double b) {
  return std::remainder(a - b, 2.0 * model::kPi);
}

}  // namespace rigtwin::daq::test

namespace rigtwin::daq::test {

/// A motor run: start-up ramp [0, ramp_s), plateau [ramp_s, ramp_s + plateau_s), run-down ramp
/// of ramp_s. Amplitude and frequency rise linearly from `start_fraction` of the plateau values
/// and fall back the same way (an eccentric motor spinning up through the inverter's ramp).
struct MotorRun {
  SineTruth plateau{};
  double ramp_s = 2.0;
  double plateau_s = 6.0;
  double start_fraction = 0.2;
  bool ramp_frequency = true;  ///< false: only the amplitude ramps
  double total_s() const { return 2.0 * ramp_s + plateau_s; }
  double profile(double t) const {  ///< 0..1 along the ramps, 1 on the plateau
    if (t < ramp_s) return t / ramp_s;
    if (t < ramp_s + plateau_s) return 1.0;
    return std::max(0.0, (total_s() - t) / ramp_s);
  }
};

/// Samples a MotorRun at fs with noise sigma; the phase integrates the frequency, so on the
/// plateau S = A sin(2 pi f t + phi_plateau) + C with phi_plateau returned through `outPhase`.
inline Record make_motor_run(const MotorRun& run, double fs_hz, double sigma, unsigned seed,
                             double* outPlateauPhase = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Record r;
  const auto n = static_cast<std::size_t>(std::llround(run.total_s() * fs_hz));
  const double dt = 1.0 / fs_hz;
  double theta = run.plateau.phase_rad;
  double f_prev = 0.0;
  bool plateau_seen = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double p = run.profile(t);
    const double scale = run.start_fraction + (1.0 - run.start_fraction) * p;
    const double f = run.plateau.frequency_hz * (run.ramp_frequency ? scale : 1.0);
    if (i > 0) theta += 2.0 * model::kPi * 0.5 * (f + f_prev) * dt;  // trapezoid
    f_prev = f;
    if (!plateau_seen && p == 1.0) {
      plateau_seen = true;
      if (outPlateauPhase) *outPlateauPhase = theta - 2.0 * model::kPi * f * t;
    }
    r.t.push_back(t);
    r.y.push_back(run.plateau.amplitude * scale * std::sin(theta) + run.plateau.offset +
                  sigma * noise(rng));
  }
  return r;
}

}  // namespace rigtwin::daq::test
