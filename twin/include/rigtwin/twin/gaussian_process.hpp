#pragma once
// A Gaussian-process surrogate of a noisy, expensive scalar response (one DEM run per point),
// for the Bayesian optimisation of bayes_opt.hpp. Rasmussen & Williams 2006, "Gaussian Processes
// for Machine Learning" (R&W below):
//   y_i = f(x_i) + e_i,  e_i ~ N(0, noise_i + nugget),  f ~ GP(m, k),
//   m = constant (its ML / GLS value for the given kernel), k = Matern-5/2 with one length per
//   input dimension (ARD, R&W Eq. 4.17 with nu = 5/2 and r^2 = sum_k (dx_k / l_k)^2).
// noise_i is KNOWN (the squared standard uncertainty of run i); the nugget is one extra
// homoscedastic variance, fitted, that absorbs what the stated uncertainties leave out (and keeps
// the covariance well conditioned). The kernel's signal variance, the lengths and the nugget
// maximise the log marginal likelihood (R&W Eq. 2.30) on standardized y, by L-BFGS with the
// analytic gradient (R&W Eq. 5.9), multi-started because the likelihood is multimodal (R&W 5.4.1).
// Everything the object returns is in y units; inputs are expected in the unit cube [0,1]^d.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <utility>

namespace rigtwin::twin {

struct GpOptions {
  double min_length = 0.03, max_length = 5.0;  ///< ARD length-scale bounds, in unit-cube units of x
  double min_nugget = 1e-6;                    ///< lower bound of the fitted nugget, in standardized y units
  int restarts = 6;                            ///< starts of the hyperparameter fit (the first is a fixed guess)
  std::uint64_t seed = 1;                      ///< of the random starts
};

/// The latent f (no observation noise) at one point, in y units.
struct GpPoint {
  double mean = 0.0, var = 0.0;
};

/// What a fit chooses, in y units: the conditioning of new data on it needs no refit.
struct GpHyperparameters {
  Eigen::VectorXd lengths;  ///< one per input dimension, unit-cube units
  double signal_var = 1.0;  ///< k(x, x), y units^2
  double nugget_var = 0.0;  ///< extra noise variance added to every observation, y units^2
  double mean = 0.0;        ///< the constant prior mean, y units
};

class GaussianProcess {
 public:
  /// x: n x d, inputs already mapped to [0,1]^d; y: n values; noise_var: n KNOWN observation
  /// variances (y units^2, >= 0). Throws std::invalid_argument for mismatched shapes, n < 2, d < 1,
  /// non-finite inputs, negative noise or inconsistent options; std::runtime_error if the
  /// covariance cannot be factorised even with jitter.
  [[nodiscard]] static GaussianProcess fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                           const Eigen::VectorXd& noise_var, const GpOptions& options = {});

  /// The posterior for given hyperparameters, no fit (n >= 1). Same checks as fit.
  [[nodiscard]] static GaussianProcess condition(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                                 const Eigen::VectorXd& noise_var, const GpHyperparameters& hyper);

  /// Latent posterior at one point, R&W Eq. 2.25-2.26 (with the constant mean, Eq. 2.38 for fixed beta).
  [[nodiscard]] GpPoint predict(const Eigen::VectorXd& x) const;

  /// Latent marginal posteriors at the rows of x (m x d): the same as predict per row, batched.
  struct Marginals {
    Eigen::VectorXd mean, var;
  };
  [[nodiscard]] Marginals predict_marginal(const Eigen::MatrixXd& x) const;

  /// Joint latent posterior at the rows of x: mean (m) and covariance (m x m), R&W Eq. 2.24.
  [[nodiscard]] std::pair<Eigen::VectorXd, Eigen::MatrixXd> predict_joint(const Eigen::MatrixXd& x) const;

  /// Same hyperparameters, one more observation (a kriging-believer fantasy, or a new run without refit).
  [[nodiscard]] GaussianProcess with_observation(const Eigen::VectorXd& x, double y, double noise_var) const;

  /// Leave-one-out predictive mean and variance of each observation y_i (its noise included), for
  /// the fixed hyperparameters, closed form R&W Eq. 5.12: mean_i = y_i - [K^-1 r]_i / [K^-1]_ii,
  /// var_i = 1 / [K^-1]_ii, with r = y - mean constant.
  struct LeaveOneOut {
    Eigen::VectorXd mean, var;
  };
  [[nodiscard]] LeaveOneOut leave_one_out() const;

  [[nodiscard]] int size() const { return static_cast<int>(x_.rows()); }
  [[nodiscard]] int dim() const { return static_cast<int>(x_.cols()); }
  [[nodiscard]] const GpHyperparameters& hyperparameters() const { return hyper_; }
  [[nodiscard]] const Eigen::VectorXd& lengths() const { return hyper_.lengths; }
  [[nodiscard]] double signal_var() const { return hyper_.signal_var; }
  [[nodiscard]] double nugget_var() const { return hyper_.nugget_var; }
  [[nodiscard]] double mean_constant() const { return hyper_.mean; }
  /// Variance added to the diagonal beyond noise + nugget to make K factorisable (0 normally).
  [[nodiscard]] double jitter_var() const { return jitter_; }
  /// R&W Eq. 2.30 of the data in y units at the hyperparameters (mean constant held fixed).
  [[nodiscard]] double log_marginal_likelihood() const { return lml_; }
  [[nodiscard]] const Eigen::MatrixXd& inputs() const { return x_; }
  [[nodiscard]] const Eigen::VectorXd& outputs() const { return y_; }
  [[nodiscard]] const Eigen::VectorXd& noise() const { return noise_; }

 private:
  GaussianProcess() = default;
  /// k(x_i, z_j) for the stored inputs (rows of x_) and the rows of z: n x m.
  [[nodiscard]] Eigen::MatrixXd cross_covariance(const Eigen::MatrixXd& z) const;

  Eigen::MatrixXd x_;
  Eigen::VectorXd y_, noise_;
  GpHyperparameters hyper_;
  Eigen::LLT<Eigen::MatrixXd> llt_;  ///< K = s2 R + diag(noise + nugget + jitter)
  Eigen::VectorXd alpha_;            ///< K^-1 (y - mean)
  double jitter_ = 0.0;
  double lml_ = 0.0;
};

}  // namespace rigtwin::twin
