#pragma once
// Bayesian calibration of the twin's contact parameters on the lab's experiments (issue 15,
// docs/calibration.md). The unknowns theta (sliding and rolling friction, surface energy,
// restitution: the ones the paper and the catalogue only assume) are fitted to the experiments'
// Eq. 8 densities after vibration. Twin runs are expensive (minutes), so the posterior is taken on
// a surrogate, as in Kennedy & O'Hagan (J. R. Stat. Soc. B 63, 425, 2001) without their
// discrepancy term:
//   1. a Gaussian process (gaussian_process.hpp) over (theta, A, f) -> the twin's predicted
//      density, trained on every twin prediction made so far, each with the run-to-run part of
//      its u as known noise (u_random: the size error and the container model's u are shared by
//      every run and would only blur the surrogate; the GP's fitted nugget adds what the u leaves
//      out, e.g. the bed-to-bed scatter of a one-replica prediction);
//   2. the likelihood of theta: the product over experiments j of
//        N(rho_j ; mu(theta, x_j), u_j^2 + s^2(theta, x_j) + n^2 + ubar_twin_j^2),
//      u_j the experiment's Eq. 8 u, mu and s^2 the surrogate's mean and latent variance, n^2 its
//      fitted nugget (the scatter of one run about the smooth response that no run's u holds:
//      one bed's chaotic response, which the experiment's one bed has as well), and ubar_twin_j
//      the mean u of the twin's predictions of experiment j (its extrapolation and size error,
//      which every prediction shares, so they are not averaged away); a uniform prior on the box
//      of each parameter (docs/calibration.md "Priors");
//   3. the posterior sampled by adaptive Metropolis on the surrogate (mcmc.hpp);
//   4. the sequential design: the next theta points are drawn from the current posterior where
//      the surrogate is least sure relative to the experiment's own u,
//        score(theta) = sum_j s^2(theta, x_j) / (s^2(theta, x_j) + n^2 + u_j^2 + ubar_twin_j^2),
//      the fraction of each experiment's variance that is the surrogate's own (a run there reduces
//      the posterior's spread most), a batch of them by the kriging believer (each chosen point
//      added at its mean before the next is chosen), sized to the jobs that run at once.
// Each design point theta is run for every experiment (one twin prediction each), so the budget
// in runs is the number of theta points times the number of experiments.
// The twin itself is behind an evaluator, so the algorithm is tested on functions with a known
// truth (tests/twin/calibration_test.cpp) as well as on the twin.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

/// A parameter the calibration can fit, with its documented physical range (the default prior).
struct CalibratedParameter {
  std::string name;   ///< friction | rolling_friction | surface_energy | restitution
  std::string unit;   ///< "1" or "J/m2"
  double lo = 0.0, hi = 0.0;  ///< the prior (uniform)
};

/// The default prior of each parameter and the physical bounds a prior must stay inside
/// (docs/calibration.md "Priors"). Throws InputError(field, ...) for an unknown name.
[[nodiscard]] CalibratedParameter default_prior(const std::string& name, const std::string& field);
/// Checks lo < hi inside the parameter's physical range (friction >= 0, restitution in (0, 1],
/// surface energy >= 0 ...); throws InputError(field, ...) saying the range.
void check_prior(const CalibratedParameter& p, const std::string& field);
/// theta (in the order of `params`) as the twin's contact parameters.
[[nodiscard]] ContactParameters contact_of(const std::vector<CalibratedParameter>& params,
                                           const std::vector<double>& theta);

/// One experiment the twin is fitted to: its Eq. 8 density after vibration with its u, and the
/// vibration it had (the surrogate's conditions, e.g. {A_mm, f_hz}; the same length for all).
struct CalibrationTarget {
  std::int64_t experiment_id = 0;
  double measured = 0.0, measured_u = 0.0;
  std::vector<double> condition;
};

/// A twin prediction of one target at one theta.
struct TargetPrediction {
  double value = 0.0, u = 0.0;
  std::int64_t prediction_id = 0;  ///< 0 where nothing is stored (tests, a fallback)
  /// The part of u that differs from run to run (point_prediction.hpp's u_random), the
  /// surrogate's noise; <= 0: u. The full u enters the likelihood (ubar_twin).
  double u_random = 0.0;
};
/// Runs the twin at each theta (physical units, in the order of the parameters) for every target;
/// returns result[i][j] for theta i and target j.
using CalibrationEvaluator =
    std::function<std::vector<std::vector<TargetPrediction>>(const std::vector<std::vector<double>>& thetas)>;

struct CalibrationOptions {
  int budget_runs = 0;       ///< twin runs in all (theta points x targets)
  int initial_points = 0;    ///< theta points of the initial Latin hypercube; 0: initial_design_points(d)
  int batch = 1;             ///< theta points proposed at once (the jobs)
  std::uint64_t seed = 1;
  int mcmc_steps = 12000;    ///< per chain (4 chains), half of it burn-in
};

/// The initial design's theta points for d parameters: 2 d + 2 (enough for the GP's d + 2
/// hyperparameters with some left to judge them; Loeppky et al. 2009 advise ~10 d for a full
/// emulator, the sequential design adds the rest where the posterior is).
[[nodiscard]] int initial_design_points(int d) noexcept;

struct ParameterPosterior {
  CalibratedParameter parameter;
  double mean = 0.0, sd = 0.0;
  std::array<double, 2> ci68{}, ci95{};
};

struct TargetFit {
  CalibrationTarget target;
  double calibrated = 0.0, calibrated_u = 0.0;  ///< surrogate at the posterior mean; u incl. the twin's
  double residual_z = 0.0;                      ///< (measured - calibrated) / sqrt(u_j^2 + calibrated_u^2)
};

/// The surrogate against held-out twin runs: leave-one-out over every run (closed form, R&W
/// Eq. 5.12), standardized residuals z = (y - mu_-i) / s_-i.
struct SurrogateCheck {
  int runs = 0;
  double rmse = 0.0;            ///< of y - mu_-i, density units
  double fraction_within_2sd = 0.0;
  double max_abs_z = 0.0;
};

struct CalibrationResult {
  std::vector<ParameterPosterior> parameters;
  std::vector<std::vector<double>> correlation;   ///< posterior correlation matrix
  std::vector<TargetFit> targets;
  std::vector<std::vector<double>> thetas;        ///< the design, physical units, in run order
  std::vector<std::vector<TargetPrediction>> predictions;  ///< per theta, per target
  SurrogateCheck surrogate;
  double mcmc_acceptance = 0.0, mcmc_rhat = 0.0;
  int rounds = 0;
};

/// Runs the design to the budget and returns the posterior. Throws InputError: "--params" when no
/// parameter is given, "--experiments" with fewer targets than parameters (saying how many are
/// needed), "--budget" when the budget does not hold the initial design (saying how many runs it
/// needs), a prior outside its range (check_prior).
[[nodiscard]] CalibrationResult calibrate(const std::vector<CalibratedParameter>& params,
                                          const std::vector<CalibrationTarget>& targets,
                                          const CalibrationEvaluator& evaluate, const CalibrationOptions& options);

}  // namespace rigtwin::twin
