#pragma once
// Editing and deleting stored experiments with an audit record (issue 18 "The lab's daily work"):
// every field an edit changes, and every value a deleted experiment had, is kept in
// experiment_audit with its old value, when and why; the record outlives the experiment. An
// edit recomputes Eq. 8 exactly as add_experiment does; what was derived from the old values (twin
// predictions, calibrations) is reported as stale, not silently changed.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

/// What refers to an experiment.
struct ExperimentDependents {
  std::vector<std::int64_t> twin_predictions;  ///< twin_predictions of it
  std::vector<std::int64_t> calibrations;      ///< twin_calibrations fitted to it
  std::vector<std::int64_t> simulations;       ///< twin runs made for it
  std::vector<std::int64_t> sensor_runs;       ///< sensor runs recorded during it
  /// A twin or a calibration uses it (sensor runs are the experiment's own data).
  [[nodiscard]] bool used_by_twin() const {
    return !twin_predictions.empty() || !calibrations.empty() || !simulations.empty();
  }
};
[[nodiscard]] ExperimentDependents experiment_dependents(Connection& db, std::int64_t id);

struct AuditEntry {
  std::int64_t id = 0;
  std::int64_t experiment_id = 0;
  std::string action;  ///< "edit" or "delete"
  std::string field;   ///< SI field name ("powder_mass_kg", "heights_after_m", "created_at"...)
  std::optional<std::string> old_value, new_value;  ///< numbers shortest round-trip, lists ';'
  std::string reason;
  std::string changed_at;
};

struct EditResult {
  std::vector<AuditEntry> changes;  ///< empty: `input` equals what is stored (nothing written)
  ExperimentDependents dependents;  ///< derived from the old values: now stale
};

/// Replaces experiment `id`'s values by `input` (checked and Eq. 8 recomputed as add_experiment
/// does; errors name add_experiment's fields), one audit row per changed field, in one
/// transaction. Throws InputError("experiment", ...) for an unknown id.
EditResult update_experiment(Connection& db, std::int64_t id, const ExperimentInput& input, const std::string& reason);

enum class DeletePolicy {
  refuse,   ///< InputError("cascade", ...) if a twin or a calibration uses it
  cascade,  ///< delete those predictions and calibrations with it
};

struct DeleteResult {
  ExperimentDependents dependents;  ///< predictions and calibrations deleted; sensor runs and
                                    ///< simulations kept, unlinked (data, and runs reusable)
  std::vector<AuditEntry> record;   ///< the deleted experiment's values, as stored in the audit
};

/// Deletes experiment `id` (its heights and densities with it) after writing every value it had
/// to the audit, in one transaction.
DeleteResult delete_experiment(Connection& db, std::int64_t id, DeletePolicy policy, const std::string& reason);

/// The audit of experiment `id`, oldest first (also after it was deleted).
[[nodiscard]] std::vector<AuditEntry> experiment_history(Connection& db, std::int64_t id);

}  // namespace rigtwin::db
