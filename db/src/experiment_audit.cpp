// Edits and deletions of experiments with their audit (rigtwin/db/experiment_audit.hpp).
#include "rigtwin/db/experiment_audit.hpp"

#include <utility>

#include "experiment_write.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "validate.hpp"

namespace rigtwin::db {

namespace {

using detail::fmt_num;

std::vector<std::int64_t> ids_of(Connection& db, const char* sql, std::int64_t id) {
  Statement st = db.prepare(sql);
  st.bind(1, id);
  std::vector<std::int64_t> out;
  while (st.step()) out.push_back(st.column_int64(0));
  return out;
}

std::string list_text(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ";") + fmt_num(x);
  return s;
}

/// The audited fields of an input, in a fixed order, as text.
/// `rig`, `powder`, `container`: the names (the input may hold ids).
std::vector<std::pair<std::string, std::string>> fields_of(const ExperimentInput& in, const std::string& rig,
                                                           const std::string& powder, const std::string& container) {
  std::vector<std::pair<std::string, std::string>> f = {
      {"rig", rig},
      {"powder", powder},
      {"container", container},
      {"powder_mass_kg", fmt_num(in.powder_mass_kg)},
      {"balance_resolution_kg", fmt_num(in.balance_resolution_kg)},
  };
  static constexpr std::array<const char*, 3> cAx = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a)
    f.emplace_back(std::string("inverter_frequency_") + cAx[a] + "_hz", fmt_num(in.inverter_frequency_hz[a]));
  for (std::size_t a = 0; a < 3; ++a)
    f.emplace_back(std::string("eccentric_setting_") + cAx[a], fmt_num(in.eccentric_setting[a]));
  f.emplace_back("vibration_duration_s", fmt_num(in.vibration_duration_s));
  f.emplace_back("carrying_table", std::string(model::to_string(in.table)));
  f.emplace_back("operator", in.operator_name);
  f.emplace_back("note", in.note);
  f.emplace_back("created_at", in.performed_at);
  f.emplace_back("heights_before_m", list_text(in.heights_before_m));
  f.emplace_back("heights_after_m", list_text(in.heights_after_m));
  return f;
}

AuditEntry write_audit(Connection& db, std::int64_t id, const char* action, const std::string& field,
                       std::optional<std::string> old_value, std::optional<std::string> new_value,
                       const std::string& reason, const std::string& at) {
  Statement st = db.prepare(
      "INSERT INTO experiment_audit (experiment_id, action, field, old_value, new_value, reason, changed_at) "
      "VALUES (?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, id).bind(2, action).bind(3, field).bind(4, old_value).bind(5, new_value).bind(6, reason).bind(7, at);
  st.run();
  return {db.last_insert_rowid(), id, action, field, std::move(old_value), std::move(new_value), reason, at};
}

}  // namespace

ExperimentDependents experiment_dependents(Connection& db, std::int64_t id) {
  ExperimentDependents d;
  d.twin_predictions = ids_of(db, "SELECT id FROM twin_predictions WHERE experiment_id = ? ORDER BY id", id);
  // Calibrations fitted to it, and any whose design used one of its predictions (their link to
  // the prediction would dangle once the prediction goes).
  d.calibrations = ids_of(db,
                          "SELECT calibration_id FROM twin_calibration_experiments WHERE experiment_id = ?1 UNION "
                          "SELECT cp.calibration_id FROM twin_calibration_predictions cp JOIN twin_predictions tp "
                          "ON tp.id = cp.prediction_id WHERE tp.experiment_id = ?1 ORDER BY 1",
                          id);
  d.simulations = ids_of(db, "SELECT id FROM simulations WHERE experiment_id = ? ORDER BY id", id);
  d.sensor_runs = ids_of(db, "SELECT id FROM sensor_runs WHERE experiment_id = ? ORDER BY id", id);
  return d;
}

EditResult update_experiment(Connection& db, std::int64_t id, const ExperimentInput& input, const std::string& reason) {
  Transaction tx(db);
  const Experiment old = get_experiment(db, id);
  const ExperimentInput before = input_of(old);
  ExperimentInput in = input;
  in.performed_at = in.performed_at.empty() ? old.created_at : normalize_utc_time(in.performed_at, "performed_at");
  const detail::PreparedExperiment p = detail::prepare_experiment(db, in);
  const auto old_fields = fields_of(before, old.rig_name, old.powder_name, old.container_name);
  const auto new_fields = fields_of(in, p.rig.name, p.powder.name, p.container.name);

  EditResult result;
  const std::string at = utc_now_iso8601();
  for (std::size_t i = 0; i < new_fields.size(); ++i)
    if (old_fields[i].second != new_fields[i].second)
      result.changes.push_back(write_audit(db, id, "edit", new_fields[i].first, old_fields[i].second,
                                           new_fields[i].second, reason, at));
  if (result.changes.empty()) return result;  // nothing differs: nothing written (tx rolls back)

  Statement st = db.prepare(
      "UPDATE experiments SET rig_id = ?, powder_id = ?, container_id = ?, powder_mass_kg = ?, "
      "balance_resolution_kg = ?, inverter_frequency_x_hz = ?, inverter_frequency_y_hz = ?, "
      "inverter_frequency_z_hz = ?, eccentric_setting_x = ?, eccentric_setting_y = ?, eccentric_setting_z = ?, "
      "vibration_duration_s = ?, carrying_table = ?, operator = ?, note = ?, created_at = ? WHERE id = ?");
  st.bind(1, p.rig.id).bind(2, p.powder.id).bind(3, p.container.id);
  detail::bind_experiment_values(st, 4, in);
  st.bind(16, in.performed_at).bind(17, id);
  st.run();
  detail::write_phases(db, id, p.phases);
  result.dependents = experiment_dependents(db, id);
  tx.commit();
  return result;
}

DeleteResult delete_experiment(Connection& db, std::int64_t id, DeletePolicy policy, const std::string& reason) {
  Transaction tx(db);
  const Experiment old = get_experiment(db, id);
  DeleteResult result;
  result.dependents = experiment_dependents(db, id);
  const auto& d = result.dependents;
  if (d.used_by_twin() && policy == DeletePolicy::refuse) {
    std::string uses;
    const auto add = [&](const char* what, const std::vector<std::int64_t>& ids) {
      if (ids.empty()) return;
      std::string list;
      for (auto i : ids) list += (list.empty() ? "" : ", ") + std::to_string(i);
      uses += (uses.empty() ? "" : "; ") + std::string(what) + " " + list;
    };
    add("twin predictions", d.twin_predictions);
    add("calibrations", d.calibrations);
    add("twin runs (simulations)", d.simulations);
    throw InputError("cascade", "experiment " + std::to_string(id) + " is used by " + uses +
                                    ": pass --cascade to delete its predictions and calibrations with it "
                                    "(its simulations and sensor runs are kept, unlinked)");
  }
  const std::string at = utc_now_iso8601();
  const auto fields = fields_of(input_of(old), old.rig_name, old.powder_name, old.container_name);
  for (const auto& [field, value] : fields)
    result.record.push_back(write_audit(db, id, "delete", field, value, std::nullopt, reason, at));
  for (auto c : d.calibrations) {
    Statement del = db.prepare("DELETE FROM twin_calibrations WHERE id = ?");
    del.bind(1, c);
    del.run();
  }
  if (!d.calibrations.empty() || !d.twin_predictions.empty()) {
    std::string removed;
    for (auto c : d.calibrations) removed += (removed.empty() ? "calibration " : ", calibration ") + std::to_string(c);
    for (auto pr : d.twin_predictions) removed += (removed.empty() ? "prediction " : ", prediction ") + std::to_string(pr);
    result.record.push_back(write_audit(db, id, "delete", "deleted_with_it", removed, std::nullopt, reason, at));
  }
  // Predictions and the heights/densities go by their ON DELETE CASCADE; simulations and sensor
  // runs by ON DELETE SET NULL (kept).
  Statement del = db.prepare("DELETE FROM experiments WHERE id = ?");
  del.bind(1, id);
  del.run();
  tx.commit();
  return result;
}

std::vector<AuditEntry> experiment_history(Connection& db, std::int64_t id) {
  Statement st = db.prepare(
      "SELECT id, experiment_id, action, field, old_value, new_value, reason, changed_at FROM experiment_audit "
      "WHERE experiment_id = ? ORDER BY id");
  st.bind(1, id);
  std::vector<AuditEntry> out;
  while (st.step()) {
    AuditEntry e;
    e.id = st.column_int64(0);
    e.experiment_id = st.column_int64(1);
    e.action = st.column_text(2);
    e.field = st.column_text(3);
    if (!st.is_null(4)) e.old_value = st.column_text(4);
    if (!st.is_null(5)) e.new_value = st.column_text(5);
    e.reason = st.column_text(6);
    e.changed_at = st.column_text(7);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace rigtwin::db
