#pragma once
// A stored calibration's surrogate, rebuilt to predict at a vibration its experiments did not
// have: the live twin of issue 17 ("the predicted packing density ... for the vibration now
// measured, with its u, from the powder's active calibration"). The GP is refitted exactly as
// calibrate()'s final one (calibration.hpp: same input space, training set, noise and options), so
// at the calibrated experiments it reproduces their stored `calibrated` values.
//
// The prediction at a condition x (e.g. {A_mm, f_hz}) propagates the posterior of theta through
// the surrogate. calibrate() keeps its posterior as mean, sd and correlation; here theta is drawn
// from that Gaussian, truncated to the prior's box (draws outside are redrawn), and
//   value = mean over draws of mu(theta, x),
//   u^2   = var over draws of mu (the parameters' part)
//         + mean over draws of s^2(theta, x) (the surrogate's own)
//         + n^2 (the nugget: one bed's scatter, which the experiment's one bed has as well)
//         + ubar_twin^2 (the u every twin prediction shares: extrapolation, size error),
// the terms of calibration.hpp's likelihood, with the parameters' uncertainty added.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/calibration.hpp"

namespace rigtwin::twin {

/// What a stored calibration holds (db::CalibrationRecord and its summary's design).
struct CalibrationDesign {
  std::vector<CalibratedParameter> params;                 ///< the priors, in theta's order
  std::vector<CalibrationTarget> targets;                  ///< each experiment's condition, measured, u
  std::vector<std::vector<double>> thetas;                 ///< the design, physical units
  std::vector<std::vector<TargetPrediction>> predictions;  ///< per theta, per target
  std::vector<double> posterior_mean, posterior_sd;        ///< physical units
  std::vector<std::vector<double>> correlation;            ///< posterior correlation (d x d; empty: none)
  std::uint64_t seed = 1;                                  ///< calibrate()'s design seed (the GP's restarts)
  std::vector<double> durations_s;  ///< per target: the vibration time its predictions are for (NaN: unknown)
  std::vector<std::string> condition_names;  ///< e.g. {"amplitude_mm", "frequency_hz"}
};

/// The design of a stored calibration: its record (priors, posterior, experiments) and its
/// summary's design (theta points and their predictions). Calibrations stored before the summary
/// kept each experiment's condition and seed (schema 8 and older rows) get the condition from
/// the experiment's sensor run again (twin/vibration.hpp, as calibrate did) and seed 1 (the
/// default). Throws InputError("calibration", ...) for a summary it cannot read.
[[nodiscard]] CalibrationDesign calibration_design(db::Connection& conn, const db::CalibrationRecord& record);

struct CalibratedPrediction {
  double value = 0.0, u = 0.0;
  double u_parameters = 0.0;  ///< sd over the posterior draws of the surrogate's mean
  double u_surrogate = 0.0;   ///< the surrogate's own latent sd (rms over the draws)
  double u_bed = 0.0;         ///< the nugget's sd
  double u_twin = 0.0;        ///< the twin's shared u (ubar_twin)
  /// A condition outside the range the experiments spanned (or, for a condition they all had the
  /// same, more than 5 % from it): the surrogate extrapolates and `note` says where.
  bool extrapolated = false;
  std::string note;
};

class CalibratedSurrogate {
 public:
  /// Refits the surrogate. Throws InputError("calibration", ...) when the design is inconsistent
  /// (no runs, rows of the wrong length, a posterior of the wrong size).
  explicit CalibratedSurrogate(const CalibrationDesign& design);
  ~CalibratedSurrogate();
  CalibratedSurrogate(CalibratedSurrogate&&) noexcept;
  CalibratedSurrogate& operator=(CalibratedSurrogate&&) noexcept;

  /// The prediction at `condition` (as the targets' conditions, e.g. {A_mm, f_hz}) with the
  /// posterior propagated by `draws` draws (seeded: the same answer for the same input). Throws
  /// InputError("condition", ...) for the wrong length or a non-finite value.
  [[nodiscard]] CalibratedPrediction predict(const std::vector<double>& condition, int draws = 256) const;
  /// The same at each target's own condition (a check: close to calibrate()'s `calibrated`).
  [[nodiscard]] std::vector<CalibratedPrediction> at_targets() const;
  /// The range of each condition over the calibrated experiments.
  [[nodiscard]] const std::vector<double>& condition_lo() const;
  [[nodiscard]] const std::vector<double>& condition_hi() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace rigtwin::twin
