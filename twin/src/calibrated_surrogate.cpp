// A stored calibration's surrogate and its predictions at new conditions (see
// calibrated_surrogate.hpp).
#include "rigtwin/twin/calibrated_surrogate.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "calibration_surrogate.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/gaussian_process.hpp"

namespace rigtwin::twin {

using namespace calibration_detail;

namespace {

void require_design(bool ok, const std::string& why) {
  if (!ok) throw InputError("calibration", why);
}

const CalibrationDesign& checked_design(const CalibrationDesign& d) {
  const std::size_t np = d.params.size();
  require_design(np > 0, "it names no parameters");
  require_design(!d.targets.empty(), "it names no experiments");
  require_design(!d.thetas.empty() && d.thetas.size() == d.predictions.size(), "its design has no runs, or not one row of "
                                                                          "predictions per parameter point");
  for (std::size_t i = 0; i < d.thetas.size(); ++i) {
    require_design(d.thetas[i].size() == np, fmt::format("design point {} has {} values for {} parameters", i, d.thetas[i].size(), np));
    require_design(d.predictions[i].size() == d.targets.size(),
            fmt::format("design point {} has {} predictions for {} experiments", i, d.predictions[i].size(), d.targets.size()));
  }
  require_design(d.posterior_mean.size() == np && d.posterior_sd.size() == np, "its posterior does not match its parameters");
  require_design(d.correlation.empty() || d.correlation.size() == np, "its correlation matrix does not match its parameters");
  return d;
}

/// The GP as calibrate()'s final surrogate: the same training set and options.
GaussianProcess fit_surrogate(const CalibrationDesign& d, const InputMap& map) {
  std::vector<Eigen::VectorXd> units;
  for (const std::vector<double>& th : d.thetas) {
    Eigen::VectorXd u(static_cast<Eigen::Index>(d.params.size()));
    for (std::size_t k = 0; k < d.params.size(); ++k) {
      u[static_cast<Eigen::Index>(k)] = (th[k] - d.params[k].lo) / (d.params[k].hi - d.params[k].lo);
    }
    units.push_back(u);
  }
  const Training tr = training_set(map, d.targets, units, d.predictions);
  GpOptions gpo;
  gpo.seed = d.seed;
  return GaussianProcess::fit(tr.x, tr.y, tr.noise, gpo);
}

}  // namespace

struct CalibratedSurrogate::Impl {
  explicit Impl(const CalibrationDesign& d)
      : design(checked_design(d)), map(input_map(design.params, design.targets)), gp(fit_surrogate(design, map)) {}
  CalibrationDesign design;
  InputMap map;
  GaussianProcess gp;
  double twin_var = 0.0;        // the mean over targets of ubar_twin^2
  Eigen::VectorXd mean_unit;    // the posterior mean on theta's unit cube
  Eigen::MatrixXd chol;         // lower factor of its covariance there
};

CalibratedSurrogate::CalibratedSurrogate(const CalibrationDesign& design) : mImpl(std::make_unique<Impl>(design)) {
  Impl& m = *mImpl;
  const auto d = static_cast<Eigen::Index>(m.design.params.size());
  const std::vector<double> tv = twin_variances(m.design.predictions, m.design.targets.size());
  for (double v : tv) m.twin_var += v / static_cast<double>(tv.size());

  m.mean_unit.resize(d);
  Eigen::MatrixXd cov(d, d);
  for (Eigen::Index a = 0; a < d; ++a) {
    const CalibratedParameter& pa = m.design.params[static_cast<std::size_t>(a)];
    m.mean_unit[a] = (m.design.posterior_mean[static_cast<std::size_t>(a)] - pa.lo) / (pa.hi - pa.lo);
    for (Eigen::Index b = 0; b < d; ++b) {
      const CalibratedParameter& pb = m.design.params[static_cast<std::size_t>(b)];
      const double r = m.design.correlation.empty()
                           ? (a == b ? 1.0 : 0.0)
                           : m.design.correlation[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
      cov(a, b) = r * m.design.posterior_sd[static_cast<std::size_t>(a)] / (pa.hi - pa.lo) *
                  m.design.posterior_sd[static_cast<std::size_t>(b)] / (pb.hi - pb.lo);
    }
  }
  cov.diagonal().array() += 1e-12;  // a parameter the data pinned exactly stays factorisable
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  m.chol = llt.info() == Eigen::Success ? Eigen::MatrixXd(llt.matrixL())
                                        : Eigen::MatrixXd(cov.diagonal().cwiseSqrt().asDiagonal());
}

CalibratedSurrogate::~CalibratedSurrogate() = default;
CalibratedSurrogate::CalibratedSurrogate(CalibratedSurrogate&&) noexcept = default;
CalibratedSurrogate& CalibratedSurrogate::operator=(CalibratedSurrogate&&) noexcept = default;

const std::vector<double>& CalibratedSurrogate::condition_lo() const { return mImpl->map.cond_lo; }
const std::vector<double>& CalibratedSurrogate::condition_hi() const { return mImpl->map.cond_hi; }

CalibratedPrediction CalibratedSurrogate::predict(const std::vector<double>& condition, int draws) const {
  const Impl& m = *mImpl;
  const std::size_t nc = m.map.cond_lo.size();
  if (condition.size() != nc) {
    throw InputError("condition", fmt::format("expected {} condition values (as the calibration's experiments), got {}",
                                              nc, condition.size()));
  }
  for (double c : condition) {
    if (!std::isfinite(c)) throw InputError("condition", "the condition must be finite");
  }
  draws = std::max(draws, 1);
  const Eigen::Index d = m.mean_unit.size();
  CalibrationTarget at;
  at.condition = condition;
  // The same draws for every call (the design's seed): a live display must not flicker by chance.
  std::mt19937_64 rng(m.design.seed * 0x9E3779B97F4A7C15ULL + 17);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd x(draws, m.map.dim());
  for (int k = 0; k < draws; ++k) {
    Eigen::VectorXd u(d);
    for (int attempt = 0;; ++attempt) {  // truncated to the prior's box by rejection
      Eigen::VectorXd z(d);
      for (Eigen::Index i = 0; i < d; ++i) z[i] = normal(rng);
      u = m.mean_unit + m.chol * z;
      if ((u.array() >= 0.0).all() && (u.array() <= 1.0).all()) break;
      if (attempt == 100) {
        u = u.cwiseMax(0.0).cwiseMin(1.0);
        break;
      }
    }
    x.row(k) = m.map.input(u, at).transpose();
  }
  const GaussianProcess::Marginals g = m.gp.predict_marginal(x);
  CalibratedPrediction p;
  p.value = g.mean.mean();
  p.u_parameters = draws > 1 ? std::sqrt((g.mean.array() - p.value).square().sum() / (draws - 1)) : 0.0;
  p.u_surrogate = std::sqrt(std::max(g.var.mean(), 0.0));
  p.u_bed = std::sqrt(m.gp.nugget_var());
  p.u_twin = std::sqrt(m.twin_var);
  p.u = std::sqrt(p.u_parameters * p.u_parameters + p.u_surrogate * p.u_surrogate + p.u_bed * p.u_bed +
                  p.u_twin * p.u_twin);
  for (std::size_t c = 0; c < nc; ++c) {
    const double lo = m.map.cond_lo[c], hi = m.map.cond_hi[c], v = condition[c];
    const bool varying = std::find(m.map.varying.begin(), m.map.varying.end(), static_cast<int>(c)) != m.map.varying.end();
    const bool outside = varying ? (v < lo || v > hi) : std::abs(v - lo) > 0.05 * std::max(std::abs(lo), 1e-12);
    if (!outside) continue;
    p.extrapolated = true;
    p.note += fmt::format("{}condition {} = {:.4g} is outside the calibrated {}", p.note.empty() ? "" : "; ", c, v,
                          varying ? fmt::format("{:.4g} to {:.4g}", lo, hi) : fmt::format("{:.4g} (all experiments)", lo));
  }
  return p;
}

std::vector<CalibratedPrediction> CalibratedSurrogate::at_targets() const {
  std::vector<CalibratedPrediction> out;
  for (const CalibrationTarget& t : mImpl->design.targets) out.push_back(predict(t.condition));
  return out;
}

}  // namespace rigtwin::twin
