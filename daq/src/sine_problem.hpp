#pragma once
// Private to the sine fits: the least-squares problem y_i ~ a sin(w tau_i) + b cos(w tau_i) + c
// on the finite samples, with tau = t - t_centre (centring keeps J^T J well conditioned; the phase
// is referred back to t = 0 at the end). A mask selects the samples in use (outlier rejection).
#include <Eigen/Dense>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace rigtwin::daq::detail {

struct LinearSolution {
  double a = 0.0, b = 0.0, c = 0.0;  ///< c includes the mean removed from y
  double ssr = std::numeric_limits<double>::infinity();
  [[nodiscard]] bool ok() const noexcept { return ssr < std::numeric_limits<double>::infinity(); }
};

class SineProblem {
 public:
  /// Keeps the finite (t, y) pairs. Throws rigtwin::InputError for mismatched lengths, fewer
  /// than `min_samples` finite samples or non-increasing finite time stamps.
  SineProblem(std::span<const double> t_s, std::span<const double> y, std::size_t min_samples);

  [[nodiscard]] std::size_t finite_count() const noexcept { return mTau.size(); }
  [[nodiscard]] std::size_t missing_count() const noexcept { return mMissing; }
  [[nodiscard]] std::size_t used_count() const noexcept { return mUsed; }
  [[nodiscard]] double centre_s() const noexcept { return mCentre_s; }
  [[nodiscard]] double span_s() const noexcept { return mSpan_s; }       ///< of the finite samples
  [[nodiscard]] double used_span_s() const;                              ///< of the samples in use
  [[nodiscard]] const std::vector<double>& times() const noexcept { return mT; }  ///< finite t
  [[nodiscard]] const std::vector<double>& values() const noexcept { return mY; }

  /// Three-parameter least squares at angular frequency omega over the samples in use.
  LinearSolution solve_linear(double omega);
  /// Gauss-Newton correction of omega at (omega, lin): the last element of the solution of
  /// J^T J d = J^T r, J = [sin, cos, 1, tau (a cos - b sin)]. NaN if singular.
  double gauss_newton_delta(double omega, const LinearSolution& lin);
  /// Covariance of (a, b, c[, omega]) at the solution: s^2 (J^T J)^-1, s^2 = SSR/(n - p).
  Eigen::Matrix4d covariance4(double omega, const LinearSolution& lin);
  Eigen::Matrix3d covariance3(double omega, const LinearSolution& lin);

  /// Re-chooses the samples in use: |residual| <= k 1.4826 MAD over all finite samples.
  /// Returns true if the set changed. Keeps at least 8 samples (otherwise no change).
  bool reject_outliers(double omega, const LinearSolution& lin, double k_sigma);
  [[nodiscard]] std::size_t rejected_count() const noexcept { return mTau.size() - mUsed; }

 private:
  void ensure_basis(double omega);

  std::vector<double> mT, mY, mTau;  // finite samples; y has its mean removed
  std::vector<unsigned char> mUse;
  std::vector<double> mSin, mCos;
  double mBasisOmega = std::numeric_limits<double>::quiet_NaN();
  double mMean = 0.0;
  double mCentre_s = 0.0;
  double mSpan_s = 0.0;
  double mUniformDt_s = 0.0;  // > 0: the finite samples are uniformly spaced by this
  std::size_t mMissing = 0;
  std::size_t mUsed = 0;
};

}  // namespace rigtwin::daq::detail
