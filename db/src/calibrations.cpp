// The twin's calibrations: insert in one transaction, read back, activate (see calibrations.hpp;
// docs/schema.md).
#include "rigtwin/db/calibrations.hpp"

#include <cmath>
#include <set>

#include "rigtwin/db/schema.hpp"
#include "validate.hpp"
#include "validate_rows.hpp"

namespace rigtwin::db {

namespace {

const std::set<std::string> cCalibratedNames = {"friction", "rolling_friction", "surface_energy", "restitution"};

void validate_calibration(Connection& db, const CalibrationRecord& r) {
  detail::require_id(db, "powders", r.powder_id, "powder_id");
  if (r.code_version.empty()) throw InputError("code_version", "must not be empty");
  if (r.status != "complete" && r.status != "budget") throw InputError("status", "expected complete or budget");
  if (r.parameters.empty()) throw InputError("parameters", "a calibration fits at least one parameter");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    const CalibrationParameterRow& p = r.parameters[i];
    const std::string where = "parameters[" + std::to_string(i) + "]";
    if (!cCalibratedNames.contains(p.name)) {
      throw InputError(where + ".name", "expected friction, rolling_friction, surface_energy or restitution, got '" +
                                            p.name + "'");
    }
    if (!seen.insert(p.name).second) throw InputError(where + ".name", "'" + p.name + "' given twice");
    if (!(p.prior_lo < p.prior_hi)) throw InputError(where + ".prior", "needs prior_lo < prior_hi");
    for (const double v : {p.mean, p.ci68_lo, p.ci68_hi, p.ci95_lo, p.ci95_hi}) detail::require_finite(v, where);
    detail::require_non_negative(p.sd, where + ".sd");
  }
  if (r.experiments.empty()) throw InputError("experiments", "a calibration is fitted to at least one experiment");
  for (std::size_t i = 0; i < r.experiments.size(); ++i) {
    const CalibrationExperimentRow& e = r.experiments[i];
    const std::string where = "experiments[" + std::to_string(i) + "]";
    detail::require_id(db, "experiments", e.experiment_id, where + ".experiment_id");
    for (const double v : {e.measured, e.calibrated, e.residual_z}) detail::require_finite(v, where);
    detail::require_non_negative(e.measured_u, where + ".measured_u");
    detail::require_non_negative(e.calibrated_u, where + ".calibrated_u");
  }
  for (const std::int64_t id : r.prediction_ids) detail::require_id(db, "twin_predictions", id, "prediction_ids");
  detail::require_json(db, r.summary_json, "summary_json");
}

CalibrationRecord read_calibration(Connection& db, Statement& st) {
  CalibrationRecord r;
  r.id = st.column_int64(0);
  r.powder_id = st.column_int64(1);
  r.created_at = st.column_text(2);
  r.code_version = st.column_text(3);
  r.status = st.column_text(4);
  r.active = st.column_int64(5) != 0;
  r.summary_json = st.column_text(6);
  Statement p = db.prepare(
      "SELECT name, unit, prior_lo, prior_hi, mean, sd, ci68_lo, ci68_hi, ci95_lo, ci95_hi "
      "FROM twin_calibration_parameters WHERE calibration_id = ? ORDER BY rowid");
  p.bind(1, r.id);
  while (p.step()) {
    r.parameters.push_back({p.column_text(0), p.column_text(1), p.column_double(2), p.column_double(3),
                            p.column_double(4), p.column_double(5), p.column_double(6), p.column_double(7),
                            p.column_double(8), p.column_double(9)});
  }
  Statement e = db.prepare(
      "SELECT experiment_id, measured, measured_u, calibrated, calibrated_u, residual_z "
      "FROM twin_calibration_experiments WHERE calibration_id = ? ORDER BY rowid");
  e.bind(1, r.id);
  while (e.step()) {
    r.experiments.push_back({e.column_int64(0), e.column_double(1), e.column_double(2), e.column_double(3),
                             e.column_double(4), e.column_double(5)});
  }
  Statement q = db.prepare(
      "SELECT prediction_id FROM twin_calibration_predictions WHERE calibration_id = ? ORDER BY prediction_id");
  q.bind(1, r.id);
  while (q.step()) r.prediction_ids.push_back(q.column_int64(0));
  return r;
}

constexpr const char* cCalibrationSelect =
    "SELECT id, powder_id, created_at, code_version, status, active, summary_json FROM twin_calibrations";

}  // namespace

std::int64_t insert_calibration(Connection& db, const CalibrationRecord& r) {
  validate_calibration(db, r);
  Transaction tx(db);
  if (r.active) {
    Statement off = db.prepare("UPDATE twin_calibrations SET active = 0 WHERE powder_id = ?");
    off.bind(1, r.powder_id);
    off.step();
  }
  Statement ins = db.prepare(
      "INSERT INTO twin_calibrations (powder_id, created_at, code_version, status, active, summary_json) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  ins.bind(1, r.powder_id);
  ins.bind(2, r.created_at.empty() ? utc_now_iso8601() : r.created_at);
  ins.bind(3, r.code_version);
  ins.bind(4, r.status);
  ins.bind(5, r.active ? 1 : 0);
  ins.bind(6, r.summary_json);
  ins.step();
  const std::int64_t id = db.last_insert_rowid();
  Statement par = db.prepare(
      "INSERT INTO twin_calibration_parameters (calibration_id, name, unit, prior_lo, prior_hi, mean, sd, ci68_lo, "
      "ci68_hi, ci95_lo, ci95_hi) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const CalibrationParameterRow& p : r.parameters) {
    par.reset();
    par.bind(1, id).bind(2, p.name).bind(3, p.unit).bind(4, p.prior_lo).bind(5, p.prior_hi).bind(6, p.mean);
    par.bind(7, p.sd).bind(8, p.ci68_lo).bind(9, p.ci68_hi).bind(10, p.ci95_lo).bind(11, p.ci95_hi);
    par.step();
  }
  Statement ex = db.prepare(
      "INSERT INTO twin_calibration_experiments (calibration_id, experiment_id, measured, measured_u, calibrated, "
      "calibrated_u, residual_z) VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (const CalibrationExperimentRow& e : r.experiments) {
    ex.reset();
    ex.bind(1, id).bind(2, e.experiment_id).bind(3, e.measured).bind(4, e.measured_u).bind(5, e.calibrated);
    ex.bind(6, e.calibrated_u).bind(7, e.residual_z);
    ex.step();
  }
  Statement pr = db.prepare(
      "INSERT OR IGNORE INTO twin_calibration_predictions (calibration_id, prediction_id) VALUES (?, ?)");
  for (const std::int64_t pid : r.prediction_ids) {
    pr.reset();
    pr.bind(1, id).bind(2, pid);
    pr.step();
  }
  tx.commit();
  return id;
}

CalibrationRecord get_calibration(Connection& db, std::int64_t id) {
  Statement st = db.prepare(std::string(cCalibrationSelect) + " WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) throw InputError("calibration", "calibration " + std::to_string(id) + " not found");
  return read_calibration(db, st);
}

std::optional<CalibrationRecord> active_calibration(Connection& db, std::int64_t powder_id) {
  Statement st = db.prepare(std::string(cCalibrationSelect) + " WHERE powder_id = ? AND active = 1");
  st.bind(1, powder_id);
  if (!st.step()) return std::nullopt;
  return read_calibration(db, st);
}

std::vector<CalibrationRecord> list_calibrations(Connection& db, std::optional<std::int64_t> powder_id) {
  Statement st = db.prepare(std::string(cCalibrationSelect) + (powder_id ? " WHERE powder_id = ?" : "") +
                            " ORDER BY id");
  if (powder_id) st.bind(1, *powder_id);
  std::vector<CalibrationRecord> out;
  while (st.step()) out.push_back(read_calibration(db, st));
  return out;
}

void activate_calibration(Connection& db, std::int64_t id) {
  const CalibrationRecord r = get_calibration(db, id);
  Transaction tx(db);
  Statement off = db.prepare("UPDATE twin_calibrations SET active = 0 WHERE powder_id = ?");
  off.bind(1, r.powder_id);
  off.step();
  Statement on = db.prepare("UPDATE twin_calibrations SET active = 1 WHERE id = ?");
  on.bind(1, id);
  on.step();
  tx.commit();
}

}  // namespace rigtwin::db
