#pragma once
// The twin's predictions stored beside the experiments (issue 14 "A twin that predicts"): the
// value a twin predicts for an experiment (its Eq. 8 bulk density after the experiment's
// vibration duration), its standard uncertainty and what that holds (the replicas' scatter, the
// extrapolation's fit and choice of law), the law, the size and whether every replica settled;
// and per replica its simulation, its extrapolated value and its fitted law with the parameters'
// covariance (JSON). One transaction per prediction; identified by a content hash (the replicas'
// run hashes + the duration + the code version), so asking again returns the stored one.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

struct PredictionReplica {
  int replica = 0;
  std::optional<std::int64_t> simulation_id;
  double value = 0.0;        ///< NaN stored as NULL (no usable fit)
  double u = 0.0;
  std::string law;           ///< the selected compaction law
  bool converged = false;    ///< the replica's run was ended by the stop rule
  std::string fit_json = "{}";
};

struct PredictionRecord {
  std::int64_t id = 0;                    ///< set by insert_prediction
  std::optional<std::int64_t> experiment_id;
  std::string content_hash;
  std::string code_version;
  std::string created_at;                 ///< set by insert_prediction when empty
  std::string quantity = "packing_density_bulk_eq8";
  double extrapolated_to_s = 0.0;
  double value = 0.0;                     ///< the prediction (corrected where `correction` says)
  double u = 0.0;                         ///< its standard uncertainty
  double u_replicas = 0.0;                ///< standard error of the replicas' mean
  double u_extrapolation = 0.0;           ///< fit + choice of law, per replica (rms)
  double raw_value = 0.0;                 ///< before any correction
  std::string correction = "none";
  /// The finite-size error of `value` at `particles` (rho(N) - rho_inf from the size study,
  /// twin/size_error.hpp), its u, and the u it adds to `u` (sqrt(size_error^2 + size_error_u^2));
  /// NaN (NULL) where it was not estimated (rows of schema < 7).
  double size_error = std::numeric_limits<double>::quiet_NaN();
  double size_error_u = std::numeric_limits<double>::quiet_NaN();
  double u_size = std::numeric_limits<double>::quiet_NaN();
  std::string law;                        ///< the law most replicas selected
  int replicas = 0;
  std::int64_t particles = 0;
  bool converged = false;                 ///< every replica settled before its cap
  std::string detail_json = "{}";
  std::vector<PredictionReplica> replica_rows;
};

/// Validates (finite duration > 0, u >= 0, replicas >= 1 and as many rows, known experiment and
/// simulations, valid JSON) and inserts in one transaction; returns the id. A record whose
/// content_hash is stored already is not inserted again: the stored id is returned.
/// Throws InputError naming the field; nothing is written then.
std::int64_t insert_prediction(Connection& db, const PredictionRecord& record);
[[nodiscard]] std::optional<std::int64_t> find_prediction_by_hash(Connection& db, const std::string& hash);
/// Throws InputError("prediction", "prediction 42 not found").
[[nodiscard]] PredictionRecord get_prediction(Connection& db, std::int64_t id);
/// The predictions of an experiment (all experiments when empty), id ascending, with replicas.
[[nodiscard]] std::vector<PredictionRecord> list_predictions(Connection& db,
                                                             std::optional<std::int64_t> experiment_id = std::nullopt);

}  // namespace rigtwin::db
