// The twin's predictions: insert in one transaction, read back (see predictions.hpp; docs/schema.md).
#include "rigtwin/db/predictions.hpp"

#include <cmath>
#include <limits>

#include "rigtwin/db/schema.hpp"
#include "validate.hpp"
#include "validate_rows.hpp"

namespace rigtwin::db {

namespace {

void validate(Connection& db, const PredictionRecord& r) {
  if (r.content_hash.empty()) throw InputError("content_hash", "must not be empty");
  if (r.code_version.empty()) throw InputError("code_version", "must not be empty");
  detail::require_name(r.quantity, "quantity");
  detail::require_positive(r.extrapolated_to_s, "extrapolated_to_s");
  if (std::isfinite(r.value)) detail::require_non_negative(r.u, "u");
  if (r.replicas < 1) throw InputError("replicas", "must be >= 1, got " + std::to_string(r.replicas));
  if (r.replica_rows.size() != static_cast<std::size_t>(r.replicas)) {
    throw InputError("replica_rows", "expected one row per replica (" + std::to_string(r.replicas) + "), got " +
                                         std::to_string(r.replica_rows.size()));
  }
  if (r.particles < 0) throw InputError("particles", "must be >= 0");
  if (std::isfinite(r.size_error_u)) detail::require_non_negative(r.size_error_u, "size_error_u");
  if (std::isfinite(r.u_size)) detail::require_non_negative(r.u_size, "u_size");
  detail::require_id(db, "experiments", r.experiment_id, "experiment_id");
  detail::require_json(db, r.detail_json, "detail_json");
  for (std::size_t i = 0; i < r.replica_rows.size(); ++i) {
    const PredictionReplica& x = r.replica_rows[i];
    const std::string where = "replica_rows[" + std::to_string(i) + "]";
    if (x.replica < 0) throw InputError(where + ".replica", "must be >= 0");
    if (std::isfinite(x.value) && !(x.u >= 0.0)) throw InputError(where + ".u", "must be >= 0");
    detail::require_id(db, "simulations", x.simulation_id, where + ".simulation_id");
    detail::require_json(db, x.fit_json, where + ".fit_json");
  }
}

std::vector<PredictionReplica> replicas_of(Connection& db, std::int64_t id) {
  Statement st = db.prepare(
      "SELECT replica, simulation_id, value, u, law, converged, fit_json FROM twin_prediction_replicas "
      "WHERE prediction_id = ? ORDER BY replica");
  st.bind(1, id);
  std::vector<PredictionReplica> out;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  while (st.step()) {
    PredictionReplica x;
    x.replica = static_cast<int>(st.column_int64(0));
    x.simulation_id = st.column_optional_int64(1);
    x.value = st.column_optional_double(2).value_or(nan);
    x.u = st.column_optional_double(3).value_or(nan);
    x.law = st.column_text(4);
    x.converged = st.column_int64(5) != 0;
    x.fit_json = st.column_text(6);
    out.push_back(std::move(x));
  }
  return out;
}

constexpr const char* cPredictionSelect =
    "SELECT id, experiment_id, content_hash, code_version, created_at, quantity, extrapolated_to_s, value, u, "
    "u_replicas, u_extrapolation, raw_value, correction, law, replicas, particles, converged, detail_json, "
    "size_error, size_error_u, u_size FROM twin_predictions";

PredictionRecord read_prediction_row(Connection& db, Statement& st) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  PredictionRecord r;
  r.id = st.column_int64(0);
  r.experiment_id = st.column_optional_int64(1);
  r.content_hash = st.column_text(2);
  r.code_version = st.column_text(3);
  r.created_at = st.column_text(4);
  r.quantity = st.column_text(5);
  r.extrapolated_to_s = st.column_double(6);
  r.value = st.column_optional_double(7).value_or(nan);
  r.u = st.column_optional_double(8).value_or(nan);
  r.u_replicas = st.column_optional_double(9).value_or(nan);
  r.u_extrapolation = st.column_optional_double(10).value_or(nan);
  r.raw_value = st.column_optional_double(11).value_or(nan);
  r.correction = st.column_text(12);
  r.law = st.column_text(13);
  r.replicas = static_cast<int>(st.column_int64(14));
  r.particles = st.column_int64(15);
  r.converged = st.column_int64(16) != 0;
  r.detail_json = st.column_text(17);
  r.size_error = st.column_optional_double(18).value_or(nan);
  r.size_error_u = st.column_optional_double(19).value_or(nan);
  r.u_size = st.column_optional_double(20).value_or(nan);
  r.replica_rows = replicas_of(db, r.id);
  return r;
}

}  // namespace

std::int64_t insert_prediction(Connection& db, const PredictionRecord& r) {
  validate(db, r);
  Transaction tx(db);
  if (const auto id = find_prediction_by_hash(db, r.content_hash)) return *id;
  Statement ins = db.prepare(
      "INSERT INTO twin_predictions (experiment_id, content_hash, code_version, created_at, quantity, "
      "extrapolated_to_s, value, u, u_replicas, u_extrapolation, raw_value, correction, law, replicas, particles, "
      "converged, detail_json, size_error, size_error_u, u_size) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, r.experiment_id);
  ins.bind(2, r.content_hash);
  ins.bind(3, r.code_version);
  ins.bind(4, r.created_at.empty() ? utc_now_iso8601() : r.created_at);
  ins.bind(5, r.quantity);
  ins.bind(6, r.extrapolated_to_s);
  ins.bind(7, detail::finite_or_null(r.value));
  ins.bind(8, detail::finite_or_null(r.u));
  ins.bind(9, detail::finite_or_null(r.u_replicas));
  ins.bind(10, detail::finite_or_null(r.u_extrapolation));
  ins.bind(11, detail::finite_or_null(r.raw_value));
  ins.bind(12, r.correction);
  ins.bind(13, r.law);
  ins.bind(14, r.replicas);
  ins.bind(15, r.particles);
  ins.bind(16, r.converged ? 1 : 0);
  ins.bind(17, r.detail_json);
  ins.bind(18, detail::finite_or_null(r.size_error));
  ins.bind(19, detail::finite_or_null(r.size_error_u));
  ins.bind(20, detail::finite_or_null(r.u_size));
  ins.step();
  const std::int64_t id = db.last_insert_rowid();
  Statement rep = db.prepare(
      "INSERT INTO twin_prediction_replicas (prediction_id, replica, simulation_id, value, u, law, converged, "
      "fit_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  for (const PredictionReplica& x : r.replica_rows) {
    rep.reset();
    rep.bind(1, id);
    rep.bind(2, x.replica);
    rep.bind(3, x.simulation_id);
    rep.bind(4, detail::finite_or_null(x.value));
    rep.bind(5, detail::finite_or_null(x.u));
    rep.bind(6, x.law);
    rep.bind(7, x.converged ? 1 : 0);
    rep.bind(8, x.fit_json);
    rep.step();
  }
  tx.commit();
  return id;
}

std::optional<std::int64_t> find_prediction_by_hash(Connection& db, const std::string& hash) {
  Statement st = db.prepare("SELECT id FROM twin_predictions WHERE content_hash = ?");
  st.bind(1, hash);
  if (!st.step()) return std::nullopt;
  return st.column_int64(0);
}

PredictionRecord get_prediction(Connection& db, std::int64_t id) {
  Statement st = db.prepare(std::string(cPredictionSelect) + " WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) throw InputError("prediction", "prediction " + std::to_string(id) + " not found");
  return read_prediction_row(db, st);
}

std::vector<PredictionRecord> list_predictions(Connection& db, std::optional<std::int64_t> experiment_id) {
  Statement st = db.prepare(std::string(cPredictionSelect) + (experiment_id ? " WHERE experiment_id = ?" : "") + " ORDER BY id");
  if (experiment_id) st.bind(1, *experiment_id);
  std::vector<PredictionRecord> out;
  while (st.step()) out.push_back(read_prediction_row(db, st));
  return out;
}

}  // namespace rigtwin::db
