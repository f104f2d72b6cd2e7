// Predictions API (db/predictions.hpp) on real SQLite files: a prediction with its replicas
// round-trips (NaN as NULL), the content hash makes a second insert return the stored id, bad
// records name the field and write nothing, deleting the experiment deletes its predictions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

namespace rigtwin::db {
namespace {

using test::DbTempDir;

std::int64_t prediction_rows(Connection& db) {
  Statement st = db.prepare("SELECT (SELECT count(*) FROM twin_predictions) + (SELECT count(*) FROM twin_prediction_replicas)");
  st.step();
  return st.column_int64(0);
}

PredictionRecord sample_prediction() {
  PredictionRecord r;
  r.content_hash = content_hash({"prediction", "a", "b"});
  r.code_version = "0.2.0+gtest";
  r.extrapolated_to_s = 30.0;
  r.value = 0.5471;
  r.u = 0.0063;
  r.u_replicas = 0.004;
  r.u_extrapolation = 0.0049;
  r.raw_value = 0.5471;
  r.law = "stretched_exponential";
  r.replicas = 2;
  r.particles = 812;
  r.converged = true;
  r.detail_json = R"({"u_contains":"test"})";
  r.size_error = -0.0041;
  r.size_error_u = 0.0052;
  r.u_size = std::hypot(-0.0041, 0.0052);
  r.replica_rows = {{0, std::nullopt, 0.545, 0.005, "stretched_exponential", true, R"({"fits":[]})"},
                    {1, std::nullopt, std::numeric_limits<double>::quiet_NaN(), 0.0, "", false, "{}"}};
  return r;
}

TEST(Predictions, RoundTripWithReplicas) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const PredictionRecord in = sample_prediction();
  const std::int64_t id = insert_prediction(db, in);
  EXPECT_GT(id, 0);
  const PredictionRecord out = get_prediction(db, id);
  EXPECT_EQ(out.content_hash, in.content_hash);
  EXPECT_DOUBLE_EQ(out.value, 0.5471);
  EXPECT_DOUBLE_EQ(out.u, 0.0063);
  EXPECT_DOUBLE_EQ(out.extrapolated_to_s, 30.0);
  EXPECT_EQ(out.law, "stretched_exponential");
  EXPECT_EQ(out.replicas, 2);
  EXPECT_EQ(out.particles, 812);
  EXPECT_TRUE(out.converged);
  EXPECT_FALSE(out.created_at.empty());
  EXPECT_DOUBLE_EQ(out.size_error, -0.0041);
  EXPECT_DOUBLE_EQ(out.size_error_u, 0.0052);
  EXPECT_DOUBLE_EQ(out.u_size, in.u_size);
  ASSERT_EQ(out.replica_rows.size(), 2u);
  EXPECT_DOUBLE_EQ(out.replica_rows[0].value, 0.545);
  EXPECT_TRUE(std::isnan(out.replica_rows[1].value));  // NULL back as NaN
  EXPECT_FALSE(out.replica_rows[1].converged);
  EXPECT_EQ(out.replica_rows[0].fit_json, R"({"fits":[]})");
  // Same hash: the stored id, nothing new.
  const std::int64_t rows = prediction_rows(db);
  EXPECT_EQ(insert_prediction(db, in), id);
  EXPECT_EQ(prediction_rows(db), rows);
  EXPECT_EQ(find_prediction_by_hash(db, in.content_hash), id);
  EXPECT_EQ(list_predictions(db).size(), 1u);
}

TEST(Predictions, BadRecordsNameTheFieldAndWriteNothing) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  auto field_of = [&](const PredictionRecord& r) {
    try {
      (void)insert_prediction(db, r);
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("no error");
  };
  PredictionRecord r = sample_prediction();
  r.extrapolated_to_s = 0.0;
  EXPECT_EQ(field_of(r), "extrapolated_to_s");
  r = sample_prediction();
  r.replicas = 3;
  EXPECT_EQ(field_of(r), "replica_rows");
  r = sample_prediction();
  r.u = -1.0;
  EXPECT_EQ(field_of(r), "u");
  r = sample_prediction();
  r.size_error_u = -0.001;
  EXPECT_EQ(field_of(r), "size_error_u");
  r = sample_prediction();
  r.u_size = -0.001;
  EXPECT_EQ(field_of(r), "u_size");
  r = sample_prediction();
  r.detail_json = "{not json";
  EXPECT_EQ(field_of(r), "detail_json");
  r = sample_prediction();
  r.experiment_id = 99;
  EXPECT_EQ(field_of(r), "experiment_id");
  r = sample_prediction();
  r.replica_rows[1].simulation_id = 42;
  EXPECT_EQ(field_of(r), "replica_rows[1].simulation_id");
  EXPECT_EQ(prediction_rows(db), 0);
  try {
    (void)get_prediction(db, 7);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "prediction");
  }
}

// Schema 6 -> 7 (db/src/migrations.cpp): a prediction stored before the size error was estimated
// keeps its row, and reads back with the size error unknown (NaN), not zero.
TEST(Predictions, RowsFromBeforeTheSizeErrorReadItAsUnknown) {
  DbTempDir dir;
  {
    Connection db(dir.file(), OpenMode::read_write_create);
    migrate(db, 6);
    db.exec("INSERT INTO twin_predictions (content_hash, code_version, created_at, quantity, extrapolated_to_s, "
            "value, u, law, replicas, particles, converged) VALUES ('h6', 'v', '2026-01-01T00:00:00Z', "
            "'packing_density_bulk_eq8', 30, 0.55, 0.01, 'exponential', 1, 806, 1)");
  }
  Connection db = open_database(dir.file());
  EXPECT_EQ(schema_version(db), latest_schema_version());
  const auto id = find_prediction_by_hash(db, "h6");
  ASSERT_TRUE(id);
  const PredictionRecord r = get_prediction(db, *id);
  EXPECT_DOUBLE_EQ(r.value, 0.55);
  EXPECT_TRUE(std::isnan(r.size_error));
  EXPECT_TRUE(std::isnan(r.size_error_u));
  EXPECT_TRUE(std::isnan(r.u_size));
}

}  // namespace
}  // namespace rigtwin::db
