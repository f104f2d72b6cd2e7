#pragma once
// Bayesian optimisation of an expensive, noisy response over the unit cube (one DEM run per point,
// `batch` runs in parallel): a maximin Latin-hypercube start, then rounds of expected improvement
// (Jones, Schonlau & Welch 1998, J. Global Optim. 13, 455) on the Gaussian process of
// gaussian_process.hpp, a round's points chosen one after another by the kriging believer
// (Ginsbourger, Le Riche & Carraro 2010, "Kriging is well-suited to parallelize optimization").
// Everything MAXIMISES and is deterministic given the seeds: each round's random numbers are
// seeded from (seed, number of evaluations so far), so a run resumed from its stored evaluations
// (prior_x, prior_y, prior_u) at a round boundary repeats the rest of the original run exactly.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "rigtwin/twin/gaussian_process.hpp"

namespace rigtwin::twin {

/// Maximin Latin hypercube in [0,1]^d: of `tries` random LHS designs (each coordinate's n strata
/// in random order, a uniform point within each), the one with the largest minimum pairwise
/// distance. Throws std::invalid_argument unless n >= 1, d >= 1, tries >= 1.
[[nodiscard]] Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int tries = 64);

/// Jones et al. 1998 Eq. 15 for MAXIMISATION: (mean - best) Phi(z) + sd phi(z), z = (mean - best) / sd;
/// max(mean - best, 0) for sd <= 0.
[[nodiscard]] double expected_improvement(double mean, double sd, double best);

struct ProposalOptions {
  int candidates = 2048;  ///< quasi-random candidates per chosen point
  int local_starts = 6;   ///< best candidates refined by a bounded local search (NLopt BOBYQA)
  std::uint64_t seed = 1;
  double min_separation = 1e-6;  ///< a proposed point's least distance to any observed or proposed point
  /// Choose by the largest latent posterior sd instead of EI (pure exploration; the kriging
  /// believer still spaces a batch, since the variance does not depend on the believed values).
  bool explore = false;
};

/// q points in [0,1]^d maximising EI over gp (best = the largest posterior mean at the observed
/// inputs, so noise in y does not inflate it), one after another by the kriging believer: each
/// chosen point is added to the gp as an observation at its posterior mean (no noise of its own;
/// the nugget still applies) before the next is chosen. Where EI vanishes everywhere the point of
/// largest posterior sd is taken instead. Points are more than min_separation apart from each
/// other and from the observed inputs. Throws std::invalid_argument unless q >= 1 and candidates >= 1.
[[nodiscard]] Eigen::MatrixXd propose_batch(const GaussianProcess& gp, int q, const ProposalOptions& options = {});

struct SurrogateMaximum {
  Eigen::VectorXd x;            ///< unit coordinates
  double mean = 0.0, sd = 0.0;  ///< latent posterior at x, y units
};

/// The maximum of the latent posterior mean over [0,1]^d (quasi-random candidates and the observed
/// inputs, then local refinement of the best few), with its latent sd.
[[nodiscard]] SurrogateMaximum posterior_mean_maximum(const GaussianProcess& gp, const ProposalOptions& options = {});

/// P(some point of the box has a larger latent value than x_best), Monte Carlo: `draws` joint
/// posterior samples at x_best and `points` space-filling points of the box (Cholesky of
/// predict_joint, jitter grown until it factorises); the fraction of draws whose maximum over the
/// points exceeds the value at x_best. A discrete check: its points are spaced ~points^(-1/d) apart.
[[nodiscard]] double probability_better_elsewhere(const GaussianProcess& gp, const Eigen::VectorXd& x_best,
                                                  int points = 256, int draws = 2000, std::uint64_t seed = 1);

/// A run's result and its standard uncertainty (y units).
struct Evaluation {
  double value = 0.0, u = 0.0;
};

/// Evaluates the rows of unit_points (each in [0,1]^d); one Evaluation per row, in order.
using BatchEvaluator = std::function<std::vector<Evaluation>(const Eigen::MatrixXd& unit_points)>;

/// The initial design a caller should ask for with `budget` evaluations in `dim` dimensions: 40 %
/// of the budget, at least 2 dim + 2 (the GP's dim lengths, signal and nugget identifiable) and at
/// most 10 dim (Loeppky, Sacks & Welch 2009, Technometrics 51, 366); a budget below 2 dim + 2 is
/// too small for the rule (the caller refuses it or sets the initial design itself).
/// Measured on a 2-D DEM response (the grid of docs/optimize_grid.json as the truth, budget 17,
/// batch 2, 30 seeds; tests/twin/bayes_opt_initial_test.cpp): 5 initial runs put the optimum within
/// one grid step of the truth's best for ~60 % of seeds, 7 (this rule) for ~85 %: with fewer than
/// ~2 dim + 3 runs the first fits' lengths are wrong and EI spends the budget on their artefacts.
/// Throws std::invalid_argument unless budget >= 1 and dim >= 1.
[[nodiscard]] int recommended_initial_design(int budget, int dim);

struct BayesOptOptions {
  int budget = 17;  ///< total evaluations, prior ones included
  /// Size of the initial maximin LHS design (prior points count towards it). 0: min(2 d + 2, budget)
  /// -- two points per dimension and two more, enough for the GP's d lengths, signal and nugget to
  /// be identifiable, and small enough that most of a budget of ~17 goes to EI rounds.
  int initial = 0;
  int batch = 1;  ///< points proposed per round (the number of workers); the last round is cut to the budget
  /// 0: every round maximises EI. k > 0: every k-th round after the initial design (rounds k, 2k, ...)
  /// is a pure-exploration round (largest posterior sd). EI with ML hyperparameters can settle on a
  /// broad hill and never look at a narrow peak the initial design missed, because the fitted GP
  /// is confidently smooth there (Jones 2001, J. Global Optim. 21, 345, Sec. 5; Bull 2011, JMLR
  /// 12, 2879, who restores convergence by mixing in such exploration steps).
  int explore_every = 0;
  std::uint64_t seed = 1;
  GpOptions gp;              ///< its seed is combined with the number of evaluations at each refit
  ProposalOptions proposal;  ///< its seed is replaced per round by one derived from `seed`
  /// Already-evaluated points (unit coordinates, values, u) that count against the budget: a
  /// resumed run passes what is stored.
  Eigen::MatrixXd prior_x;
  Eigen::VectorXd prior_y, prior_u;
};

struct BayesOptResult {
  Eigen::MatrixXd x;  ///< every evaluation, prior ones first, in order (unit coordinates)
  Eigen::VectorXd y, u;
  SurrogateMaximum optimum;                   ///< of the final GP's posterior mean
  double probability_better_elsewhere = 0.0;  ///< at optimum.x, for the final GP
  int rounds = 0;                             ///< calls of the evaluator by this run (initial design included)
  std::optional<GaussianProcess> gp;          ///< refit on all evaluations at the end
};

/// Maximises the evaluated response over [0,1]^dim. Throws std::invalid_argument when dim < 1,
/// batch < 1, budget < 2, budget < the initial design, or the prior points' shapes or values are
/// bad; std::runtime_error when the evaluator returns the wrong number of results or a non-finite
/// value or u < 0.
[[nodiscard]] BayesOptResult maximize(const BatchEvaluator& evaluate, int dim, const BayesOptOptions& options);

}  // namespace rigtwin::twin
