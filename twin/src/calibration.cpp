// Bayesian calibration of the contact parameters on the surrogate (see calibration.hpp).
#include "rigtwin/twin/calibration.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/bayes_opt.hpp"
#include "rigtwin/twin/gaussian_process.hpp"
#include "rigtwin/twin/mcmc.hpp"
#include "calibration_surrogate.hpp"

namespace rigtwin::twin {

using namespace calibration_detail;

namespace {

/// A parameter's default prior and its physical bounds (docs/calibration.md "Priors").
struct PriorEntry {
  const char* name;
  const char* unit;
  double lo, hi;          ///< default prior
  double min, max;        ///< physical range a prior must stay in
  bool min_open;          ///< restitution > 0
};
// Sliding friction of metal powders in DEM calibrations spans 0.1-0.8 (e.g. Nan et al., Powder
// Technol. 2017; Meier et al. 2019); the paper's 0.3 (material.cpp) is inside. Rolling friction
// (dimensionless mu_r, Eq. 14) 0-0.3 covers the calibrated values of gas-atomised powders (0.001-
// 0.1) and irregular ones. Surface energy of AM metal powders: 0.1 mJ/m2 measured (Meier et al.,
// Powder Technol. 343, 855, 2019); the prior spans 0-1 mJ/m2. Restitution of metal particle
// impacts at low speed 0.3-0.95 (reference-physics.md "Restitution").
constexpr std::array<PriorEntry, 4> cPriors = {{
    {"friction", "1", 0.05, 0.8, 0.0, 2.0, false},
    {"rolling_friction", "1", 0.0, 0.3, 0.0, 1.0, false},
    {"surface_energy", "J/m2", 0.0, 1e-3, 0.0, 2.0, false},
    {"restitution", "1", 0.2, 0.95, 0.0, 1.0, true},
}};

const PriorEntry& prior_entry(const std::string& name, const std::string& field) {
  for (const PriorEntry& e : cPriors) {
    if (name == e.name) return e;
  }
  throw InputError(field, fmt::format("unknown parameter '{}' (expected friction, rolling_friction, surface_energy or "
                                      "restitution)",
                                      name));
}

/// theta from [0, 1]^d back to physical units.
double from_unit(const CalibratedParameter& p, double u) { return p.lo + u * (p.hi - p.lo); }

/// The posterior's log density on theta's unit cube (calibration.hpp, step 2).
struct LogPosterior {
  const GaussianProcess* gp;
  const InputMap* map;
  const std::vector<CalibrationTarget>* targets;
  std::vector<double> twin_var;  ///< ubar_twin_j^2
  double operator()(const Eigen::VectorXd& u) const {
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      if (!(u[k] >= 0.0 && u[k] <= 1.0)) return -std::numeric_limits<double>::infinity();
    }
    // Every experiment's surrogate point in one predict_marginal: one cross-covariance and one
    // triangular solve per MCMC step instead of one per experiment.
    Eigen::MatrixXd z(static_cast<Eigen::Index>(targets->size()), map->dim());
    for (std::size_t j = 0; j < targets->size(); ++j)
      z.row(static_cast<Eigen::Index>(j)) = map->input(u, (*targets)[j]).transpose();
    const GaussianProcess::Marginals g = gp->predict_marginal(z);
    double lp = 0.0;
    for (std::size_t j = 0; j < targets->size(); ++j) {
      const CalibrationTarget& t = (*targets)[j];
      const auto jj = static_cast<Eigen::Index>(j);
      const double var = t.measured_u * t.measured_u + std::max(g.var(jj), 0.0) + gp->nugget_var() + twin_var[j];
      const double r = t.measured - g.mean(jj);
      lp += -0.5 * (r * r / var + std::log(2.0 * std::numbers::pi * var));
    }
    return lp;
  }
};

/// The next `q` theta points (unit cube): posterior draws scored by the fraction of each
/// experiment's variance that is the surrogate's (calibration.hpp, step 4), by kriging believer.
std::vector<Eigen::VectorXd> propose_thetas(GaussianProcess gp, const InputMap& map,
                                            const std::vector<CalibrationTarget>& targets,
                                            const std::vector<double>& twin_var, const Eigen::MatrixXd& draws, int q,
                                            const std::vector<Eigen::VectorXd>& taken) {
  std::vector<Eigen::VectorXd> out;
  const Eigen::Index stride = std::max<Eigen::Index>(1, draws.rows() / 400);
  for (int k = 0; k < q; ++k) {
    double best = -1.0;
    Eigen::VectorXd pick;
    for (Eigen::Index r = 0; r < draws.rows(); r += stride) {
      const Eigen::VectorXd u = draws.row(r).transpose();
      bool near = false;
      for (const auto& t : taken) near = near || (t - u).norm() < 1e-3;
      for (const auto& t : out) near = near || (t - u).norm() < 1e-3;
      if (near) continue;
      double score = 0.0;
      for (std::size_t j = 0; j < targets.size(); ++j) {
        const double s2 = std::max(gp.predict(map.input(u, targets[j])).var, 0.0);
        score += s2 / (s2 + gp.nugget_var() + targets[j].measured_u * targets[j].measured_u + twin_var[j]);
      }
      if (score > best) {
        best = score;
        pick = u;
      }
    }
    if (pick.size() == 0) break;
    out.push_back(pick);
    for (const CalibrationTarget& t : targets) {
      const Eigen::VectorXd z = map.input(pick, t);
      gp = gp.with_observation(z, gp.predict(z).mean, 0.0);
    }
  }
  return out;
}

}  // namespace

CalibratedParameter default_prior(const std::string& name, const std::string& field) {
  const PriorEntry& e = prior_entry(name, field);
  return {e.name, e.unit, e.lo, e.hi};
}

void check_prior(const CalibratedParameter& p, const std::string& field) {
  const PriorEntry& e = prior_entry(p.name, field);
  const bool lo_ok = e.min_open ? p.lo > e.min : p.lo >= e.min;
  if (!std::isfinite(p.lo) || !std::isfinite(p.hi) || !lo_ok || p.hi > e.max || !(p.lo < p.hi)) {
    throw InputError(field, fmt::format("{} prior {:g}:{:g} ({}) is outside its physical range: LO < HI within {}{:g}, "
                                        "{:g}]",
                                        p.name, p.lo, p.hi, p.unit, e.min_open ? "(" : "[", e.min, e.max));
  }
}

ContactParameters contact_of(const std::vector<CalibratedParameter>& params, const std::vector<double>& theta) {
  ContactParameters c;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const std::string& n = params[i].name;
    if (n == "friction") c.friction = theta[i];
    else if (n == "rolling_friction") c.rolling_friction = theta[i];
    else if (n == "surface_energy") c.surface_energy_j_m2 = theta[i];
    else if (n == "restitution") c.restitution = theta[i];
  }
  return c;
}

int initial_design_points(int d) noexcept { return 2 * d + 2; }

CalibrationResult calibrate(const std::vector<CalibratedParameter>& params,
                            const std::vector<CalibrationTarget>& targets, const CalibrationEvaluator& evaluate,
                            const CalibrationOptions& o) {
  if (params.empty()) throw InputError("--params", "name at least one parameter to calibrate");
  for (const CalibratedParameter& p : params) check_prior(p, "--prior");
  const int d = static_cast<int>(params.size());
  if (static_cast<int>(targets.size()) < d) {
    throw InputError("--experiments", fmt::format("{} parameter(s) need at least {} experiments (each gives one "
                                                  "density); got {}",
                                                  d, d, targets.size()));
  }
  const int k = static_cast<int>(targets.size());
  const int n0 = o.initial_points > 0 ? o.initial_points : initial_design_points(d);
  if (o.budget_runs < n0 * k) {
    throw InputError("--budget", fmt::format("the initial design needs {} runs ({} parameter points x {} experiments); "
                                             "got {}",
                                             n0 * k, n0, k, o.budget_runs));
  }
  const int max_points = o.budget_runs / k;
  const InputMap map = input_map(params, targets);

  CalibrationResult res;
  std::vector<Eigen::VectorXd> units;
  auto run = [&](const std::vector<Eigen::VectorXd>& batch) {
    std::vector<std::vector<double>> thetas;
    for (const Eigen::VectorXd& u : batch) {
      std::vector<double> th(static_cast<std::size_t>(d));
      for (int i = 0; i < d; ++i) th[static_cast<std::size_t>(i)] = from_unit(params[static_cast<std::size_t>(i)], u[i]);
      thetas.push_back(th);
    }
    const auto preds = evaluate(thetas);
    if (preds.size() != thetas.size()) throw std::logic_error("calibrate: the evaluator returned the wrong count");
    for (std::size_t i = 0; i < thetas.size(); ++i) {
      if (preds[i].size() != targets.size()) throw std::logic_error("calibrate: one prediction per experiment needed");
      units.push_back(batch[i]);
      res.thetas.push_back(thetas[i]);
      res.predictions.push_back(preds[i]);
    }
    ++res.rounds;
  };

  const Eigen::MatrixXd lhs = latin_hypercube(n0, d, o.seed);
  std::vector<Eigen::VectorXd> first;
  for (Eigen::Index r = 0; r < lhs.rows(); ++r) first.push_back(lhs.row(r).transpose());
  run(first);

  GpOptions gpo;
  gpo.seed = o.seed;
  McmcOptions mo;
  mo.steps = o.mcmc_steps;
  mo.burn_in = o.mcmc_steps / 2;
  mo.seed = o.seed;
  const Eigen::VectorXd lo = Eigen::VectorXd::Zero(d), hi = Eigen::VectorXd::Ones(d);
  for (;;) {
    const Training tr = training_set(map, targets, units, res.predictions);
    const GaussianProcess gp = GaussianProcess::fit(tr.x, tr.y, tr.noise, gpo);
    const LogPosterior lp{&gp, &map, &targets, twin_variances(res.predictions, targets.size())};
    mo.seed = o.seed + static_cast<std::uint64_t>(res.rounds);
    const McmcResult mc = sample_posterior(std::cref(lp), lo, hi, mo);
    const int left = max_points - static_cast<int>(units.size());
    if (left <= 0) {
      // The final posterior, on the surrogate trained on every run.
      const PosteriorSummary s = summarize(mc.samples);
      res.mcmc_acceptance = mc.acceptance;
      res.mcmc_rhat = mc.rhat_max;
      for (int i = 0; i < d; ++i) {
        const CalibratedParameter& p = params[static_cast<std::size_t>(i)];
        const double w = p.hi - p.lo;
        ParameterPosterior pp{p, from_unit(p, s.mean[i]), s.sd[i] * w,
                              {from_unit(p, s.ci68[static_cast<std::size_t>(i)][0]),
                               from_unit(p, s.ci68[static_cast<std::size_t>(i)][1])},
                              {from_unit(p, s.ci95[static_cast<std::size_t>(i)][0]),
                               from_unit(p, s.ci95[static_cast<std::size_t>(i)][1])}};
        res.parameters.push_back(pp);
      }
      res.correlation.assign(static_cast<std::size_t>(d), std::vector<double>(static_cast<std::size_t>(d), 0.0));
      for (int a = 0; a < d; ++a) {
        for (int b = 0; b < d; ++b) res.correlation[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] = s.correlation(a, b);
      }
      for (std::size_t j = 0; j < targets.size(); ++j) {
        const GpPoint g = gp.predict(map.input(s.mean, targets[j]));
        TargetFit f;
        f.target = targets[j];
        f.calibrated = g.mean;
        f.calibrated_u = std::sqrt(std::max(g.var, 0.0) + gp.nugget_var() + lp.twin_var[j]);
        f.residual_z = (targets[j].measured - g.mean) /
                       std::sqrt(targets[j].measured_u * targets[j].measured_u + f.calibrated_u * f.calibrated_u);
        res.targets.push_back(f);
      }
      const GaussianProcess::LeaveOneOut loo = gp.leave_one_out();
      SurrogateCheck& c = res.surrogate;
      c.runs = static_cast<int>(tr.y.size());
      int within = 0;
      double ss = 0.0;
      for (Eigen::Index r = 0; r < tr.y.size(); ++r) {
        const double e = tr.y[r] - loo.mean[r];
        const double z = e / std::sqrt(std::max(loo.var[r], 1e-300));
        ss += e * e;
        within += std::abs(z) <= 2.0 ? 1 : 0;
        c.max_abs_z = std::max(c.max_abs_z, std::abs(z));
      }
      c.rmse = std::sqrt(ss / static_cast<double>(tr.y.size()));
      c.fraction_within_2sd = static_cast<double>(within) / static_cast<double>(tr.y.size());
      return res;
    }
    const int q = std::min(std::max(1, o.batch), left);
    std::vector<Eigen::VectorXd> next = propose_thetas(gp, map, targets, lp.twin_var, mc.samples, q, units);
    if (next.empty()) {
      // Every posterior draw sits on a run already made: fill the batch from a fresh hypercube.
      const Eigen::MatrixXd fill = latin_hypercube(q, d, o.seed + 7919u * static_cast<std::uint64_t>(res.rounds));
      for (Eigen::Index r = 0; r < fill.rows(); ++r) next.push_back(fill.row(r).transpose());
    }
    spdlog::info("calibrate: round {}, {} of {} parameter points run, next {}", res.rounds, units.size(), max_points,
                 next.size());
    run(next);
  }
}

}  // namespace rigtwin::twin
