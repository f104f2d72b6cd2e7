// The Gaussian-process surrogate (see gaussian_process.hpp).
#include "rigtwin/twin/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigtwin::twin {
namespace {

const double cGpSqrt5 = std::sqrt(5.0);

/// Matern-5/2 correlation at scaled distance r (R&W Eq. 4.17, nu = 5/2).
double gp_matern52(double r) { return (1.0 + cGpSqrt5 * r + 5.0 / 3.0 * r * r) * std::exp(-cGpSqrt5 * r); }

/// -(1/r) dk/dr / s2 = (5/3)(1 + sqrt5 r) exp(-sqrt5 r): finite at r = 0, so dk/dlog l_k =
/// s2 * this * dx_k^2 / l_k^2 needs no special case for coincident points.
double gp_matern52_radial(double r) { return 5.0 / 3.0 * (1.0 + cGpSqrt5 * r) * std::exp(-cGpSqrt5 * r); }

/// The rows of x over the length scales: the scaled distance of two points is then the plain
/// Euclidean distance of their rows, with no temporary per pair (a copy per pair was most of the
/// calibration's MCMC time).
Eigen::MatrixXd gp_scaled_rows(const Eigen::MatrixXd& x, const Eigen::VectorXd& lengths) {
  return x.array().rowwise() / lengths.transpose().array();
}

/// Correlation matrix R_ij = k(x_i, x_j) / s2 of the rows of x.
Eigen::MatrixXd gp_correlation(const Eigen::MatrixXd& x, const Eigen::VectorXd& lengths) {
  const Eigen::Index n = x.rows();
  const Eigen::MatrixXd xs = gp_scaled_rows(x, lengths);
  Eigen::MatrixXd r(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    r(i, i) = 1.0;
    for (Eigen::Index j = 0; j < i; ++j) r(i, j) = r(j, i) = gp_matern52((xs.row(i) - xs.row(j)).norm());
  }
  return r;
}

/// Cholesky of k + jitter I, the jitter grown from 0 through 1e-12 .. 1e-4 times the mean diagonal
/// (the usual remedy for a numerically indefinite K, R&W Sec. 3.4.3 / Appendix A.4). False if none works.
bool gp_factorize(const Eigen::MatrixXd& k, Eigen::LLT<Eigen::MatrixXd>& llt, double& jitter) {
  const double scale = std::max(k.diagonal().mean(), std::numeric_limits<double>::min());
  jitter = 0.0;
  for (int attempt = 0; attempt < 10; ++attempt) {
    if (attempt > 0) jitter = scale * std::pow(10.0, attempt - 13);
    Eigen::MatrixXd kj = k;
    kj.diagonal().array() += jitter;
    llt.compute(kj);
    if (llt.info() == Eigen::Success && llt.matrixLLT().diagonal().minCoeff() > 0.0) return true;
  }
  return false;
}

void gp_check_data(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& noise_var,
                   Eigen::Index min_n) {
  if (x.cols() < 1) throw std::invalid_argument("GaussianProcess: inputs need at least one column");
  if (x.rows() != y.size() || y.size() != noise_var.size())
    throw std::invalid_argument("GaussianProcess: x rows, y and noise_var sizes differ");
  if (x.rows() < min_n)
    throw std::invalid_argument("GaussianProcess: needs at least " + std::to_string(min_n) + " points");
  if (!x.allFinite() || !y.allFinite() || !noise_var.allFinite())
    throw std::invalid_argument("GaussianProcess: non-finite input");
  if ((noise_var.array() < 0.0).any()) throw std::invalid_argument("GaussianProcess: negative noise variance");
}

/// The fit's objective on standardized data: theta = (log l_1..l_d, log s2, log nugget).
struct GpLikelihood {
  const Eigen::MatrixXd* x = nullptr;
  Eigen::VectorXd y, noise;          // standardized
  std::vector<Eigen::MatrixXd> dx2;  // (x_ik - x_jk)^2 per dimension k
  std::vector<double> best_theta;
  double best_value = -std::numeric_limits<double>::infinity();
  int evaluations = 0;

  /// R&W Eq. 2.30 with the constant mean at its GLS / ML value beta(theta); its gradient is Eq. 5.9
  /// with alpha = K^-1 (y - beta): beta is a stationary point in beta, so its own dependence on
  /// theta drops out of the total derivative.
  double operator()(const std::vector<double>& theta, std::vector<double>& grad) {
    ++evaluations;
    const Eigen::Index n = x->rows(), d = x->cols();
    Eigen::VectorXd lengths(d);
    for (Eigen::Index k = 0; k < d; ++k) lengths(k) = std::exp(theta[static_cast<std::size_t>(k)]);
    const double s2 = std::exp(theta[static_cast<std::size_t>(d)]);
    const double sn2 = std::exp(theta[static_cast<std::size_t>(d + 1)]);
    Eigen::MatrixXd r(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j <= i; ++j) {
        double q = 0.0;
        for (Eigen::Index k = 0; k < d; ++k) q += dx2[static_cast<std::size_t>(k)](i, j) / (lengths(k) * lengths(k));
        r(i, j) = r(j, i) = std::sqrt(q);
      }
    }
    const Eigen::MatrixXd corr = r.unaryExpr([](double v) { return gp_matern52(v); });
    Eigen::MatrixXd kmat = s2 * corr;
    kmat.diagonal().array() += noise.array() + sn2;
    Eigen::LLT<Eigen::MatrixXd> llt;
    double jitter = 0.0;
    if (!gp_factorize(kmat, llt, jitter)) {
      // Cannot happen with the nugget floor > 0 short of overflow; steer the optimiser away.
      if (!grad.empty()) std::fill(grad.begin(), grad.end(), 0.0);
      return -1e300;
    }
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd kinv_one = llt.solve(ones);
    const double beta = kinv_one.dot(y) / kinv_one.sum();
    const Eigen::VectorXd resid = y - beta * ones;
    const Eigen::VectorXd alpha = llt.solve(resid);
    const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    const double value =
        -0.5 * resid.dot(alpha) - 0.5 * log_det - 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
    if (!grad.empty()) {
      const Eigen::MatrixXd w = alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
      const Eigen::MatrixXd radial = r.unaryExpr([](double v) { return gp_matern52_radial(v); });
      for (Eigen::Index k = 0; k < d; ++k) {
        const double inv_l2 = 1.0 / (lengths(k) * lengths(k));
        grad[static_cast<std::size_t>(k)] =
            0.5 * s2 * inv_l2 * (w.array() * radial.array() * dx2[static_cast<std::size_t>(k)].array()).sum();
      }
      grad[static_cast<std::size_t>(d)] = 0.5 * s2 * (w.array() * corr.array()).sum();
      grad[static_cast<std::size_t>(d + 1)] = 0.5 * sn2 * w.trace();
    }
    if (std::isfinite(value) && value > best_value) {
      best_value = value;
      best_theta = theta;
    }
    return value;
  }
};

double gp_nlopt_objective(const std::vector<double>& theta, std::vector<double>& grad, void* data) {
  return (*static_cast<GpLikelihood*>(data))(theta, grad);
}

}  // namespace

GaussianProcess GaussianProcess::condition(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                           const Eigen::VectorXd& noise_var, const GpHyperparameters& hyper) {
  gp_check_data(x, y, noise_var, 1);
  if (hyper.lengths.size() != x.cols() || !(hyper.lengths.array() > 0.0).all() || !hyper.lengths.allFinite() ||
      !(hyper.signal_var > 0.0) || !std::isfinite(hyper.signal_var) || !(hyper.nugget_var >= 0.0) ||
      !std::isfinite(hyper.nugget_var) || !std::isfinite(hyper.mean))
    throw std::invalid_argument("GaussianProcess::condition: bad hyperparameters");
  GaussianProcess gp;
  gp.x_ = x;
  gp.y_ = y;
  gp.noise_ = noise_var;
  gp.hyper_ = hyper;
  Eigen::MatrixXd k = hyper.signal_var * gp_correlation(x, hyper.lengths);
  k.diagonal().array() += noise_var.array() + hyper.nugget_var;
  if (!gp_factorize(k, gp.llt_, gp.jitter_))
    throw std::runtime_error("GaussianProcess: covariance not positive definite even with jitter");
  const Eigen::VectorXd resid = y.array() - hyper.mean;
  gp.alpha_ = gp.llt_.solve(resid);
  const double log_det = 2.0 * gp.llt_.matrixLLT().diagonal().array().log().sum();
  gp.lml_ = -0.5 * resid.dot(gp.alpha_) - 0.5 * log_det -
            0.5 * static_cast<double>(x.rows()) * std::log(2.0 * std::numbers::pi);
  return gp;
}

GaussianProcess GaussianProcess::fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                     const Eigen::VectorXd& noise_var, const GpOptions& options) {
  gp_check_data(x, y, noise_var, 2);
  if (!(options.min_length > 0.0) || !(options.max_length > options.min_length) || !(options.min_nugget > 0.0) ||
      options.restarts < 1)
    throw std::invalid_argument("GaussianProcess::fit: bad options");
  const Eigen::Index n = x.rows(), d = x.cols();
  // Standardize y so that the hyperparameter bounds below mean the same for any units.
  const double y_mean = y.mean();
  const double y_sd = std::sqrt((y.array() - y_mean).square().sum() / static_cast<double>(n - 1));
  const double scale = y_sd > 0.0 ? y_sd : 1.0;

  GpLikelihood like;
  like.x = &x;
  like.y = (y.array() - y_mean) / scale;
  like.noise = noise_var / (scale * scale);
  for (Eigen::Index k = 0; k < d; ++k) {
    Eigen::MatrixXd m(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) m(i, j) = (x(i, k) - x(j, k)) * (x(i, k) - x(j, k));
    like.dx2.push_back(std::move(m));
  }

  // Bounds of theta. Signal variance 1e-3..1e2 of the standardized variance: below, the data are
  // all noise; above, a trend the constant mean and the longest length cannot carry. Nugget up to
  // 10: beyond it the data would be pure noise in standardized units.
  const auto nd = static_cast<std::size_t>(d);
  std::vector<double> lower(nd + 2), upper(nd + 2);
  for (std::size_t k = 0; k < nd; ++k) {
    lower[k] = std::log(options.min_length);
    upper[k] = std::log(options.max_length);
  }
  lower[nd] = std::log(1e-3);
  upper[nd] = std::log(1e2);
  lower[nd + 1] = std::log(options.min_nugget);
  upper[nd + 1] = std::max(std::log(10.0), lower[nd + 1] + 1.0);

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int start = 0; start < options.restarts; ++start) {
    std::vector<double> theta(nd + 2);
    if (start == 0) {
      // A fixed guess: a fifth of the box, unit signal variance, a small nugget.
      for (std::size_t k = 0; k < nd; ++k) theta[k] = std::log(0.2);
      theta[nd] = 0.0;
      theta[nd + 1] = std::log(1e-3);
    } else {
      for (std::size_t k = 0; k < nd; ++k) theta[k] = lower[k] + unit(rng) * (upper[k] - lower[k]);
      theta[nd] = std::log(0.1) + unit(rng) * std::log(100.0);
      theta[nd + 1] = lower[nd + 1] + unit(rng) * (std::log(0.1) - lower[nd + 1]);
    }
    for (std::size_t k = 0; k < nd + 2; ++k) theta[k] = std::clamp(theta[k], lower[k], upper[k]);
    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(nd + 2));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_max_objective(gp_nlopt_objective, &like);
    opt.set_ftol_rel(1e-10);
    opt.set_xtol_rel(1e-8);
    opt.set_maxeval(400);
    double value = 0.0;
    try {
      opt.optimize(theta, value);
    } catch (const std::exception&) {
      // roundoff_limited and the like: the best point seen so far (kept by `like`) is still good.
    }
  }
  if (like.best_theta.empty()) throw std::runtime_error("GaussianProcess::fit: the likelihood could not be evaluated");

  // Back to y units; the mean constant is the GLS estimate at the chosen theta.
  GpHyperparameters hyper;
  hyper.lengths.resize(d);
  for (std::size_t k = 0; k < nd; ++k) hyper.lengths(static_cast<Eigen::Index>(k)) = std::exp(like.best_theta[k]);
  hyper.signal_var = std::exp(like.best_theta[nd]) * scale * scale;
  hyper.nugget_var = std::exp(like.best_theta[nd + 1]) * scale * scale;
  Eigen::MatrixXd k = hyper.signal_var * gp_correlation(x, hyper.lengths);
  k.diagonal().array() += noise_var.array() + hyper.nugget_var;
  Eigen::LLT<Eigen::MatrixXd> llt;
  double jitter = 0.0;
  if (!gp_factorize(k, llt, jitter))
    throw std::runtime_error("GaussianProcess: covariance not positive definite even with jitter");
  const Eigen::VectorXd kinv_one = llt.solve(Eigen::VectorXd::Ones(n));
  hyper.mean = kinv_one.dot(y) / kinv_one.sum();
  return condition(x, y, noise_var, hyper);
}

Eigen::MatrixXd GaussianProcess::cross_covariance(const Eigen::MatrixXd& z) const {
  if (z.cols() != x_.cols()) throw std::invalid_argument("GaussianProcess: point dimension differs from the inputs'");
  if (!z.allFinite()) throw std::invalid_argument("GaussianProcess: non-finite point");
  const Eigen::MatrixXd xs = gp_scaled_rows(x_, hyper_.lengths), zs = gp_scaled_rows(z, hyper_.lengths);
  Eigen::MatrixXd k(x_.rows(), z.rows());
  for (Eigen::Index j = 0; j < z.rows(); ++j)
    for (Eigen::Index i = 0; i < x_.rows(); ++i) k(i, j) = hyper_.signal_var * gp_matern52((xs.row(i) - zs.row(j)).norm());
  return k;
}

GpPoint GaussianProcess::predict(const Eigen::VectorXd& x) const {
  const Marginals m = predict_marginal(x.transpose());
  return {m.mean(0), m.var(0)};
}

GaussianProcess::Marginals GaussianProcess::predict_marginal(const Eigen::MatrixXd& x) const {
  const Eigen::MatrixXd ks = cross_covariance(x);
  // R&W Eq. 2.25-2.26 via L (Algorithm 2.1): v = L^-1 k*, var = k** - v^T v.
  const Eigen::MatrixXd v = llt_.matrixL().solve(ks);
  Marginals out;
  out.mean = (ks.transpose() * alpha_).array() + hyper_.mean;
  out.var = (hyper_.signal_var - v.colwise().squaredNorm().transpose().array()).max(0.0);
  return out;
}

std::pair<Eigen::VectorXd, Eigen::MatrixXd> GaussianProcess::predict_joint(const Eigen::MatrixXd& x) const {
  const Eigen::MatrixXd ks = cross_covariance(x);
  const Eigen::MatrixXd v = llt_.matrixL().solve(ks);
  Eigen::VectorXd mean = (ks.transpose() * alpha_).array() + hyper_.mean;
  Eigen::MatrixXd cov = hyper_.signal_var * gp_correlation(x, hyper_.lengths) - v.transpose() * v;
  cov = 0.5 * (cov + cov.transpose()).eval();
  // The same floor as predict_marginal, so that diag(cov) equals predict's var.
  for (Eigen::Index i = 0; i < cov.rows(); ++i) cov(i, i) = std::max(cov(i, i), 0.0);
  return {mean, cov};
}

GaussianProcess GaussianProcess::with_observation(const Eigen::VectorXd& x, double y, double noise_var) const {
  if (x.size() != x_.cols()) throw std::invalid_argument("GaussianProcess::with_observation: dimension differs");
  Eigen::MatrixXd xs(x_.rows() + 1, x_.cols());
  xs << x_, x.transpose();
  Eigen::VectorXd ys(y_.size() + 1), ns(noise_.size() + 1);
  ys << y_, y;
  ns << noise_, noise_var;
  return condition(xs, ys, ns, hyper_);
}

GaussianProcess::LeaveOneOut GaussianProcess::leave_one_out() const {
  const Eigen::MatrixXd kinv = llt_.solve(Eigen::MatrixXd::Identity(x_.rows(), x_.rows()));
  LeaveOneOut out;
  out.var = kinv.diagonal().cwiseInverse();
  out.mean = y_.array() - alpha_.array() * out.var.array();
  return out;
}

}  // namespace rigtwin::twin
