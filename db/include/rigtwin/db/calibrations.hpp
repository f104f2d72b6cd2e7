#pragma once
// The twin's calibrations (issue 15 "Calibrate the twin"): the contact parameters fitted to a
// powder's experiments, stored as a record of what was fitted (each parameter's prior range and
// posterior: mean, sd, 68 % and 95 % intervals), what it was fitted to (each experiment's measured
// Eq. 8 density and u against the calibrated twin's, the residual in units of the combined u),
// which twin predictions it used, and the surrogate's check. One powder has at most one active
// calibration; `twin run`, `sweep` and `optimize` apply it unless told otherwise.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

struct CalibrationParameterRow {
  std::string name;                  ///< friction | rolling_friction | surface_energy | restitution
  std::string unit;                  ///< "1" or "J/m2"
  double prior_lo = 0.0, prior_hi = 0.0;
  double mean = 0.0, sd = 0.0;
  double ci68_lo = 0.0, ci68_hi = 0.0, ci95_lo = 0.0, ci95_hi = 0.0;
};

struct CalibrationExperimentRow {
  std::int64_t experiment_id = 0;
  double measured = 0.0, measured_u = 0.0;  ///< Eq. 8 after vibration and its u
  double calibrated = 0.0, calibrated_u = 0.0;  ///< the calibrated twin (surrogate at the posterior mean)
  double residual_z = 0.0;                  ///< (measured - calibrated) / combined u
};

struct CalibrationRecord {
  std::int64_t id = 0;                      ///< set by insert_calibration
  std::int64_t powder_id = 0;
  std::string created_at;                   ///< set when empty
  std::string code_version;
  std::string status = "complete";          ///< complete | budget (stopped at its run budget; same thing)
  bool active = true;
  std::vector<CalibrationParameterRow> parameters;
  std::vector<CalibrationExperimentRow> experiments;
  std::vector<std::int64_t> prediction_ids; ///< the twin predictions it was trained on
  std::string summary_json = "{}";          ///< correlations, MCMC diagnostics, surrogate check, design
};

/// Validates (known powder, >= 1 parameter with lo < hi and finite posterior, >= 1 experiment,
/// known experiments and predictions, valid JSON) and inserts in one transaction; an active
/// record makes the powder's other calibrations inactive. Throws InputError naming the field;
/// nothing is written then.
std::int64_t insert_calibration(Connection& db, const CalibrationRecord& record);
/// Throws InputError("calibration", "calibration 42 not found").
[[nodiscard]] CalibrationRecord get_calibration(Connection& db, std::int64_t id);
/// The powder's active calibration, if any.
[[nodiscard]] std::optional<CalibrationRecord> active_calibration(Connection& db, std::int64_t powder_id);
/// Every calibration (of one powder when given), id ascending.
[[nodiscard]] std::vector<CalibrationRecord> list_calibrations(Connection& db,
                                                               std::optional<std::int64_t> powder_id = std::nullopt);
/// Makes `id` its powder's active calibration (the others inactive); throws when not found.
void activate_calibration(Connection& db, std::int64_t id);

}  // namespace rigtwin::db
