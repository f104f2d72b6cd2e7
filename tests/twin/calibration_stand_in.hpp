#pragma once
// The calibration tests' stand-in for the twin (calibration_test.cpp, calibrated_surrogate_test.cpp):
// a smooth density law with the shape of the paper's Fig. 7 whose truth is known, each "run"
// with its own u and noise, and synthetic experiments made by the same law.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "rigtwin/twin/calibration.hpp"

namespace rigtwin::twin {

/// The stand-in's density at friction mu, restitution e and Gamma (its "vibration").
inline double law_density(double mu, double e, double gamma) {
  const double s = gamma / (1.0 + gamma);
  return 0.58 + 0.05 * s - 0.06 * mu * (1.0 - 0.5 * s) - 0.03 * (e - 0.5) * s;
}

/// Conditions {A_mm, f_hz} whose Gamma = A (2 pi f)^2 / g spans 0.3..3 over `n` experiments.
inline std::vector<double> condition_for(int j, int n) {
  const double gamma = 0.3 * std::pow(10.0, static_cast<double>(j) / std::max(1, n - 1));
  const double f = 20.0;
  const double a_m = gamma * 9.80665 / std::pow(2.0 * std::numbers::pi * f, 2);
  return {a_m * 1e3, f};
}
inline double gamma_of(const std::vector<double>& c) { return c[0] * 1e-3 * std::pow(2.0 * std::numbers::pi * c[1], 2) / 9.80665; }

struct StandIn {
  std::vector<CalibratedParameter> params;
  std::vector<CalibrationTarget> targets;
  std::vector<double> truth;
  double run_u = 0.002;
  std::uint64_t noise_seed = 0;
  int calls = 0;

  CalibrationEvaluator evaluator() {
    return [this](const std::vector<std::vector<double>>& thetas) {
      std::vector<std::vector<TargetPrediction>> out;
      for (const auto& th : thetas) {
        ++calls;
        std::vector<TargetPrediction> row;
        for (std::size_t j = 0; j < targets.size(); ++j) {
          // Each run's noise is a function of its inputs (as a stored run is of its hash).
          std::seed_seq seq{static_cast<std::uint32_t>(noise_seed), static_cast<std::uint32_t>(j),
                            static_cast<std::uint32_t>(std::llround(th[0] * 1e6)),
                            static_cast<std::uint32_t>(th.size() > 1 ? std::llround(th[1] * 1e6) : 0)};
          std::mt19937_64 rng(seq);
          std::normal_distribution<double> n(0.0, run_u);
          const double mu = th[0], e = th.size() > 1 ? th[1] : 0.5;
          row.push_back({law_density(mu, e, gamma_of(targets[j].condition)) + n(rng), run_u, 0});
        }
        out.push_back(row);
      }
      return out;
    };
  }
};

inline StandIn make_stand_in(int parameters, int experiments, std::uint64_t seed) {
  StandIn s;
  s.params.push_back(default_prior("friction", "test"));
  if (parameters > 1) s.params.push_back(default_prior("restitution", "test"));
  std::mt19937_64 rng(seed);
  for (const auto& p : s.params) s.truth.push_back(std::uniform_real_distribution<double>(
      p.lo + 0.1 * (p.hi - p.lo), p.hi - 0.1 * (p.hi - p.lo))(rng));
  std::normal_distribution<double> noise(0.0, 0.003);
  for (int j = 0; j < experiments; ++j) {
    CalibrationTarget t;
    t.experiment_id = j + 1;
    t.condition = condition_for(j, experiments);
    const double e = parameters > 1 ? s.truth[1] : 0.5;
    t.measured = law_density(s.truth[0], e, gamma_of(t.condition)) + noise(rng);
    t.measured_u = 0.003;
    s.targets.push_back(t);
  }
  s.noise_seed = seed * 7 + 1;
  return s;
}

}  // namespace rigtwin::twin
