#pragma once
// The calibration's surrogate input space and training set (calibration.hpp, steps 1-2), shared by
// calibrate() and CalibratedSurrogate (calibrated_surrogate.hpp), which rebuilds the same GP from
// a stored calibration to predict at a vibration its experiments did not have.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/calibration.hpp"

namespace rigtwin::twin::calibration_detail {

/// The surrogate's input space: theta's unit cube, then each condition that varies across the
/// targets mapped onto [0, 1] over the targets' range (a constant condition is no input).
struct InputMap {
  std::vector<CalibratedParameter> params;
  std::vector<int> varying;            ///< condition indices that are inputs
  std::vector<double> cond_lo, cond_hi;
  [[nodiscard]] int dim() const { return static_cast<int>(params.size() + varying.size()); }
  [[nodiscard]] Eigen::VectorXd input(const Eigen::VectorXd& theta_unit, const CalibrationTarget& t) const {
    Eigen::VectorXd z(dim());
    z.head(theta_unit.size()) = theta_unit;
    for (std::size_t k = 0; k < varying.size(); ++k) {
      const int c = varying[k];
      z[static_cast<Eigen::Index>(params.size() + k)] =
          (t.condition[static_cast<std::size_t>(c)] - cond_lo[static_cast<std::size_t>(c)]) /
          (cond_hi[static_cast<std::size_t>(c)] - cond_lo[static_cast<std::size_t>(c)]);
    }
    return z;
  }
};

inline InputMap input_map(const std::vector<CalibratedParameter>& params, const std::vector<CalibrationTarget>& targets) {
  InputMap m;
  m.params = params;
  const std::size_t nc = targets.front().condition.size();
  for (const CalibrationTarget& t : targets) {
    if (t.condition.size() != nc) throw InputError("experiments", "every experiment needs the same conditions");
  }
  m.cond_lo.assign(nc, std::numeric_limits<double>::infinity());
  m.cond_hi.assign(nc, -std::numeric_limits<double>::infinity());
  for (const CalibrationTarget& t : targets) {
    for (std::size_t c = 0; c < nc; ++c) {
      m.cond_lo[c] = std::min(m.cond_lo[c], t.condition[c]);
      m.cond_hi[c] = std::max(m.cond_hi[c], t.condition[c]);
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    if (m.cond_hi[c] - m.cond_lo[c] > 1e-12 * std::max(1.0, std::abs(m.cond_hi[c]))) m.varying.push_back(static_cast<int>(c));
  }
  return m;
}

/// Everything the design has run, as the surrogate's training set.
struct Training {
  Eigen::MatrixXd x;
  Eigen::VectorXd y, noise;
};

inline Training training_set(const InputMap& map, const std::vector<CalibrationTarget>& targets,
                      const std::vector<Eigen::VectorXd>& theta_units,
                      const std::vector<std::vector<TargetPrediction>>& preds) {
  const Eigen::Index n = static_cast<Eigen::Index>(theta_units.size() * targets.size());
  Training t{Eigen::MatrixXd(n, map.dim()), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < theta_units.size(); ++i) {
    for (std::size_t j = 0; j < targets.size(); ++j, ++row) {
      t.x.row(row) = map.input(theta_units[i], targets[j]).transpose();
      t.y[row] = preds[i][j].value;
      const double u = preds[i][j].u_random > 0.0 ? preds[i][j].u_random : preds[i][j].u;
      t.noise[row] = u * u;
    }
  }
  return t;
}

/// ubar_twin_j^2: the square of the mean u of the twin's predictions of target j (calibration.hpp,
/// step 2), the part every prediction shares.
inline std::vector<double> twin_variances(const std::vector<std::vector<TargetPrediction>>& preds, std::size_t ntargets) {
  std::vector<double> v(ntargets, 0.0);
  for (std::size_t j = 0; j < ntargets; ++j) {
    double s = 0.0;
    for (const auto& row : preds) s += row[j].u;
    const double mean_u = s / static_cast<double>(preds.size());
    v[j] = mean_u * mean_u;
  }
  return v;
}

}  // namespace rigtwin::twin::calibration_detail
