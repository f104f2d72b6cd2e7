// Bayesian optimisation over the unit cube (see bayes_opt.hpp).
#include "rigtwin/twin/bayes_opt.hpp"
#include "rigtwin/twin/seed_mix.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace rigtwin::twin {
namespace {

/// Independent-looking seeds from (seed, counter) (seed_mix.hpp).
std::uint64_t bo_mix(std::uint64_t seed, std::uint64_t counter) { return mix_seed(seed, counter + 1); }

/// m points of the R_d low-discrepancy sequence (Roberts 2018: x_i = frac(s + i alpha), alpha_k =
/// phi_d^-(k+1), phi_d the root of x^(d+1) = x + 1) under a random shift s (Cranley-Patterson
/// rotation, so each round's candidates differ): Sobol-like coverage in any d, no tables.
Eigen::MatrixXd bo_quasi_random(int m, int d, std::mt19937_64& rng) {
  double phi = 2.0;
  for (int it = 0; it < 60; ++it) phi = std::pow(1.0 + phi, 1.0 / (d + 1));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd alpha(d), shift(d);
  for (int k = 0; k < d; ++k) {
    alpha(k) = std::fmod(std::pow(1.0 / phi, k + 1), 1.0);
    shift(k) = unit(rng);
  }
  Eigen::MatrixXd x(m, d);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < d; ++k) {
      const double v = shift(k) + (i + 1) * alpha(k);
      x(i, k) = v - std::floor(v);
    }
  return x;
}

double bo_min_distance(const Eigen::VectorXd& x, const Eigen::MatrixXd& points) {
  if (points.rows() == 0) return std::numeric_limits<double>::infinity();
  return (points.rowwise() - x.transpose()).rowwise().norm().minCoeff();
}

/// Bounded derivative-free local maximisation of f over [0,1]^d from x0 (NLopt LN_BOBYQA, Powell
/// 2009); returns the best point seen (an NLopt round-off stop keeps it).
struct BoLocal {
  const std::function<double(const Eigen::VectorXd&)>* f = nullptr;
  Eigen::VectorXd best_x;
  double best_value = -std::numeric_limits<double>::infinity();
};

double bo_local_objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* local = static_cast<BoLocal*>(data);
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const double value = (*local->f)(v);
  if (value > local->best_value) {
    local->best_value = value;
    local->best_x = v;
  }
  return value;
}

std::pair<Eigen::VectorXd, double> bo_refine(const std::function<double(const Eigen::VectorXd&)>& f,
                                             const Eigen::VectorXd& x0) {
  const auto d = static_cast<unsigned>(x0.size());
  BoLocal local;
  local.f = &f;
  nlopt::opt opt(nlopt::LN_BOBYQA, d);
  opt.set_lower_bounds(0.0);
  opt.set_upper_bounds(1.0);
  opt.set_max_objective(bo_local_objective, &local);
  opt.set_xtol_abs(1e-7);
  opt.set_maxeval(60 * static_cast<int>(d) + 40);
  opt.set_initial_step(0.02);
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  for (double& v : x) v = std::clamp(v, 0.0, 1.0);
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const std::exception&) {
    // Round-off limited or similar: the best point seen is kept below.
  }
  if (local.best_x.size() == 0) return {x0, f(x0)};
  return {local.best_x, local.best_value};
}

/// Indices of v from largest to smallest (stable, so ties keep the candidate order).
std::vector<Eigen::Index> bo_descending(const Eigen::VectorXd& v) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(v.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return v(a) > v(b); });
  return order;
}

void bo_check_proposal(const ProposalOptions& options) {
  if (options.candidates < 1 || options.local_starts < 0 || !(options.min_separation >= 0.0))
    throw std::invalid_argument("bayes_opt: bad ProposalOptions");
}

}  // namespace

Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int tries) {
  if (n < 1 || d < 1 || tries < 1) throw std::invalid_argument("latin_hypercube: needs n, d, tries >= 1");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd best;
  double best_spread = -1.0;
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int t = 0; t < tries; ++t) {
    Eigen::MatrixXd x(n, d);
    for (int k = 0; k < d; ++k) {
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int i = 0; i < n; ++i) x(i, k) = (perm[static_cast<std::size_t>(i)] + unit(rng)) / n;
    }
    double spread = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) spread = std::min(spread, (x.row(i) - x.row(j)).norm());
    if (spread > best_spread) {
      best_spread = spread;
      best = std::move(x);
    }
  }
  return best;
}

double expected_improvement(double mean, double sd, double best) {
  if (!(sd > 0.0)) return std::max(mean - best, 0.0);
  const double z = (mean - best) / sd;
  const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  return std::max((mean - best) * cdf + sd * pdf, 0.0);
}

Eigen::MatrixXd propose_batch(const GaussianProcess& gp, int q, const ProposalOptions& options) {
  if (q < 1) throw std::invalid_argument("propose_batch: q must be >= 1");
  bo_check_proposal(options);
  const int d = gp.dim();
  std::mt19937_64 rng(options.seed);
  GaussianProcess work = gp;
  Eigen::MatrixXd chosen(q, d);
  for (int j = 0; j < q; ++j) {
    // The incumbent is the best posterior mean at the data (noise-robust; the fantasies included).
    const double best = work.predict_marginal(work.inputs()).mean.maxCoeff();
    const Eigen::MatrixXd cand = bo_quasi_random(options.candidates, d, rng);
    const auto m = work.predict_marginal(cand);
    Eigen::VectorXd ei(cand.rows());
    for (Eigen::Index i = 0; i < cand.rows(); ++i) ei(i) = expected_improvement(m.mean(i), std::sqrt(m.var(i)), best);
    const auto accepted = [&](const Eigen::VectorXd& x) {
      return bo_min_distance(x, work.inputs()) > options.min_separation;
    };
    const std::function<double(const Eigen::VectorXd&)> ei_at = [&](const Eigen::VectorXd& x) {
      const GpPoint p = work.predict(x);
      return expected_improvement(p.mean, std::sqrt(p.var), best);
    };
    Eigen::VectorXd pick;
    double pick_ei = 0.0;
    const auto order = bo_descending(ei);
    for (const Eigen::Index i : order) {  // the best acceptable candidate
      if (accepted(cand.row(i).transpose())) {
        pick = cand.row(i).transpose();
        pick_ei = ei(i);
        break;
      }
    }
    const auto starts = options.explore
                            ? std::size_t{0}
                            : std::min<std::size_t>(order.size(), static_cast<std::size_t>(options.local_starts));
    for (std::size_t s = 0; s < starts && ei(order[s]) > 0.0; ++s) {
      const auto [x, value] = bo_refine(ei_at, cand.row(order[s]).transpose());
      if (value > pick_ei && accepted(x)) {
        pick = x;
        pick_ei = value;
      }
    }
    if (options.explore || !(pick_ei > 0.0)) {
      // EI has underflowed everywhere (a confident GP): explore where it is least sure.
      pick.resize(0);
      for (const Eigen::Index i : bo_descending(m.var)) {
        if (accepted(cand.row(i).transpose())) {
          pick = cand.row(i).transpose();
          break;
        }
      }
    }
    if (pick.size() == 0) throw std::runtime_error("propose_batch: no candidate is apart from the observed points");
    chosen.row(j) = pick.transpose();
    // Kriging believer (Ginsbourger et al. 2010): believe the posterior mean, keep the hyperparameters.
    if (j + 1 < q) work = work.with_observation(pick, work.predict(pick).mean, 0.0);
  }
  return chosen;
}

SurrogateMaximum posterior_mean_maximum(const GaussianProcess& gp, const ProposalOptions& options) {
  bo_check_proposal(options);
  const int d = gp.dim();
  std::mt19937_64 rng(options.seed);
  const Eigen::MatrixXd quasi = bo_quasi_random(options.candidates, d, rng);
  Eigen::MatrixXd cand(quasi.rows() + gp.size(), d);
  cand << quasi, gp.inputs().cwiseMax(0.0).cwiseMin(1.0);
  const Eigen::VectorXd mean = gp.predict_marginal(cand).mean;
  const auto order = bo_descending(mean);
  SurrogateMaximum best;
  best.x = cand.row(order.front()).transpose();
  best.mean = mean(order.front());
  const std::function<double(const Eigen::VectorXd&)> mean_at = [&](const Eigen::VectorXd& x) {
    return gp.predict(x).mean;
  };
  const auto starts = std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(options.local_starts, 1)));
  for (std::size_t s = 0; s < starts; ++s) {
    const auto [x, value] = bo_refine(mean_at, cand.row(order[s]).transpose());
    if (value > best.mean) {
      best.x = x;
      best.mean = value;
    }
  }
  const GpPoint p = gp.predict(best.x);
  best.mean = p.mean;
  best.sd = std::sqrt(p.var);
  return best;
}

double probability_better_elsewhere(const GaussianProcess& gp, const Eigen::VectorXd& x_best, int points, int draws,
                                    std::uint64_t seed) {
  if (points < 1 || draws < 1) throw std::invalid_argument("probability_better_elsewhere: points, draws must be >= 1");
  if (x_best.size() != gp.dim()) throw std::invalid_argument("probability_better_elsewhere: x_best dimension");
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd z(points + 1, gp.dim());
  z << x_best.transpose(), bo_quasi_random(points, gp.dim(), rng);
  const auto [mean, cov] = gp.predict_joint(z);
  // The posterior covariance is singular to round-off near the data; a jitter of up to 1e-4 of
  // its mean variance (R&W Appendix A.2 on sampling) makes it factorisable.
  const double scale = std::max(cov.diagonal().mean(), std::numeric_limits<double>::min());
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool ok = false;
  for (int attempt = 0; attempt < 10 && !ok; ++attempt) {
    Eigen::MatrixXd c = cov;
    c.diagonal().array() += attempt == 0 ? 0.0 : scale * std::pow(10.0, attempt - 13);
    llt.compute(c);
    ok = llt.info() == Eigen::Success;
  }
  if (!ok) throw std::runtime_error("probability_better_elsewhere: posterior covariance cannot be factorised");
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd e(points + 1, draws);
  for (Eigen::Index c = 0; c < e.cols(); ++c)
    for (Eigen::Index r = 0; r < e.rows(); ++r) e(r, c) = normal(rng);
  const Eigen::MatrixXd f = (llt.matrixL() * e).colwise() + mean;
  int better = 0;
  for (Eigen::Index c = 0; c < f.cols(); ++c) better += f.col(c).tail(points).maxCoeff() > f(0, c) ? 1 : 0;
  return static_cast<double>(better) / draws;
}

int recommended_initial_design(int budget, int dim) {
  if (budget < 1 || dim < 1) throw std::invalid_argument("recommended_initial_design: budget and dim must be >= 1");
  return std::clamp((2 * budget + 4) / 5, 2 * dim + 2, 10 * dim);  // ceil(0.4 budget)
}

BayesOptResult maximize(const BatchEvaluator& evaluate, int dim, const BayesOptOptions& options) {
  if (dim < 1) throw std::invalid_argument("maximize: dim must be >= 1");
  if (options.batch < 1) throw std::invalid_argument("maximize: batch must be >= 1");
  if (options.budget < 2) throw std::invalid_argument("maximize: budget must be >= 2 (the GP needs two points)");
  if (options.initial < 0 || options.initial > options.budget)
    throw std::invalid_argument("maximize: the initial design must lie in [0, budget]");
  if (options.explore_every < 0) throw std::invalid_argument("maximize: explore_every must be >= 0");
  if (!evaluate) throw std::invalid_argument("maximize: no evaluator");
  const Eigen::Index n_prior = options.prior_y.size();
  if (options.prior_u.size() != n_prior || options.prior_x.rows() != n_prior ||
      (n_prior > 0 && options.prior_x.cols() != dim))
    throw std::invalid_argument("maximize: prior_x, prior_y, prior_u shapes differ");
  if (n_prior > 0 &&
      (!options.prior_x.allFinite() || !options.prior_y.allFinite() || !options.prior_u.allFinite() ||
       (options.prior_u.array() < 0.0).any() || options.prior_x.minCoeff() < 0.0 || options.prior_x.maxCoeff() > 1.0))
    throw std::invalid_argument("maximize: prior points must be finite, in [0,1], with u >= 0");
  const int initial = options.initial > 0 ? options.initial : std::min(2 * dim + 2, options.budget);

  BayesOptResult result;
  result.x.resize(n_prior, dim);
  if (n_prior > 0) result.x = options.prior_x;
  result.y = options.prior_y;
  result.u = options.prior_u;
  const auto run = [&](const Eigen::MatrixXd& points) {
    const std::vector<Evaluation> out = evaluate(points);
    if (static_cast<Eigen::Index>(out.size()) != points.rows())
      throw std::runtime_error("maximize: the evaluator returned " + std::to_string(out.size()) + " results for " +
                               std::to_string(points.rows()) + " points");
    const Eigen::Index n = result.y.size(), m = points.rows();
    result.x.conservativeResize(n + m, dim);
    result.y.conservativeResize(n + m);
    result.u.conservativeResize(n + m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Evaluation& e = out[static_cast<std::size_t>(i)];
      if (!std::isfinite(e.value) || !std::isfinite(e.u) || e.u < 0.0)
        throw std::runtime_error("maximize: the evaluator returned a non-finite value or a bad u");
      result.x.row(n + i) = points.row(i);
      result.y(n + i) = e.value;
      result.u(n + i) = e.u;
    }
    ++result.rounds;
  };
  const auto fit_now = [&]() {
    GpOptions gp_options = options.gp;
    gp_options.seed = bo_mix(options.gp.seed, static_cast<std::uint64_t>(result.y.size()));
    return GaussianProcess::fit(result.x, result.y, result.u.array().square().matrix(), gp_options);
  };

  // The initial design: the same LHS whatever was given as prior, its first n_prior rows taken as
  // done, so that a run resumed inside its initial design evaluates what the original did.
  if (n_prior < initial) {
    const Eigen::MatrixXd lhs = latin_hypercube(initial, dim, bo_mix(options.seed, 0xd1ce));
    run(lhs.bottomRows(initial - n_prior));
  }
  while (result.y.size() < options.budget) {
    const GaussianProcess gp = fit_now();
    const auto n = static_cast<std::uint64_t>(result.y.size());
    ProposalOptions proposal = options.proposal;
    proposal.seed = bo_mix(options.seed, n + 1);
    // The round's number is a function of n alone (not of where a resumed run began).
    const int done = static_cast<int>(n);
    const int bo_round = done >= initial ? (done - initial) / options.batch + 1 : 1;
    proposal.explore = options.explore_every > 0 && bo_round % options.explore_every == 0;
    const int q = std::min<int>(options.batch, options.budget - static_cast<int>(result.y.size()));
    run(propose_batch(gp, q, proposal));
  }

  result.gp = fit_now();
  ProposalOptions final_search = options.proposal;
  final_search.seed = bo_mix(options.seed, 0xf17a1);
  result.optimum = posterior_mean_maximum(*result.gp, final_search);
  result.probability_better_elsewhere =
      probability_better_elsewhere(*result.gp, result.optimum.x, 256, 2000, bo_mix(options.seed, 0xbe77e7));
  return result;
}

}  // namespace rigtwin::twin
