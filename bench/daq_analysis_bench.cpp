// Issue 4 "Speed": analysis of 9 channels x 60 s x 5 kHz in under 1 s. Each iteration runs the
// full per-channel pipeline of `rigtwin daq analyze` (steady window + robust four-parameter
// fit) on nine synthetic channels with start-up/run-down ramps, noise and 0.5 % spikes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/daq/spectrum.hpp"
#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace {

using rigtwin::model::kPi;

constexpr double kFs_hz = 5000.0;
constexpr double kDuration_s = 60.0;
constexpr int kChannels = 9;

struct Rig {
  std::vector<double> t;
  std::vector<std::vector<double>> y;  // per channel (m)
};

/// Nine channels: 3 s ramps at each end, 48-50 Hz plateau, 0.2-1 mm, sigma 5 um, 0.5 % spikes.
const Rig& rig() {
  static const Rig r = [] {
    Rig out;
    const auto n = static_cast<std::size_t>(kDuration_s * kFs_hz);
    out.t.resize(n);
    for (std::size_t i = 0; i < n; ++i) out.t[i] = static_cast<double>(i) / kFs_hz;
    std::mt19937_64 rng(42);
    std::normal_distribution<double> noise(0.0, 5e-6);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int c = 0; c < kChannels; ++c) {
      const double amp = (0.2 + 0.1 * c) * 1e-3, f = 48.0 + 0.25 * c, phi = 0.3 * c;
      std::vector<double> y(n);
      double theta = phi;
      for (std::size_t i = 0; i < n; ++i) {
        const double t = out.t[i];
        const double ramp = std::min({1.0, t / 3.0, (kDuration_s - t) / 3.0});
        const double s = 0.2 + 0.8 * ramp;
        theta += 2.0 * kPi * f * s / kFs_hz;
        y[i] = amp * s * std::sin(theta) + noise(rng) + (u(rng) < 0.005 ? 10.0 * amp : 0.0);
      }
      out.y.push_back(std::move(y));
    }
    return out;
  }();
  return r;
}

void BM_AnalyzeNineChannels60s5kHz(benchmark::State& state) {
  const Rig& r = rig();
  for (auto _ : state) {
    for (const auto& y : r.y) {
      auto e = rigtwin::daq::estimate_vibration(r.t, y);
      benchmark::DoNotOptimize(e);
    }
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(kChannels) * static_cast<double>(r.t.size()),
      benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AnalyzeNineChannels60s5kHz)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The parts, one channel each, to see where the time goes.
void BM_SpectralPeakOneChannel(benchmark::State& state) {
  const Rig& r = rig();
  for (auto _ : state) benchmark::DoNotOptimize(rigtwin::daq::estimate_spectral_peak(r.t, r.y[0]));
}
BENCHMARK(BM_SpectralPeakOneChannel)->Unit(benchmark::kMillisecond);

void BM_SteadyWindowOneChannel(benchmark::State& state) {
  const Rig& r = rig();
  for (auto _ : state) benchmark::DoNotOptimize(rigtwin::daq::find_steady_window(r.t, r.y[0]));
}
BENCHMARK(BM_SteadyWindowOneChannel)->Unit(benchmark::kMillisecond);

void BM_FourParameterFitOneChannel(benchmark::State& state) {
  const Rig& r = rig();
  for (auto _ : state) benchmark::DoNotOptimize(rigtwin::daq::fit_sine_4param(r.t, r.y[0]));
}
BENCHMARK(BM_FourParameterFitOneChannel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
