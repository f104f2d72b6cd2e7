// Migrations keyed on PRAGMA user_version, refusal of newer files, foreign keys.
#include "rigtwin/db/schema.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

bool has_table(Connection& db, const char* name) {
  Statement st = db.prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  st.bind(1, name);
  return st.step();
}

}  // namespace

TEST(Schema, MigratesAnEmptyFileToTheLatestVersion) {
  DbTempDir dir;
  {
    Connection db = open_database(dir.file());
    EXPECT_EQ(schema_version(db), latest_schema_version());
  }
  Connection db(dir.file(), OpenMode::read_only);  // persisted, not just in the connection
  EXPECT_EQ(schema_version(db), latest_schema_version());
  for (const char* t : {"rigs", "rig_motors", "eccentric_calibration", "powders", "powder_psd_points", "containers",
                        "experiments", "height_readings", "experiment_densities", "sensor_runs", "sensor_samples",
                        "sensor_quarantine", "sensor_events", "simulations", "simulation_results",
                        "simulation_series"})
    EXPECT_TRUE(has_table(db, t)) << t;
  Statement ic = db.prepare("PRAGMA integrity_check");
  ASSERT_TRUE(ic.step());
  EXPECT_EQ(ic.column_text(0), "ok");
}

TEST(Schema, MigratesStepByStepKeepingData) {
  DbTempDir dir;
  {
    Connection db(dir.file());
    migrate(db, 1);
    EXPECT_EQ(schema_version(db), 1);
    EXPECT_FALSE(has_table(db, "sensor_runs"));
    ensure_default_rig(db);
  }
  Connection db = open_database(dir.file());
  EXPECT_EQ(schema_version(db), latest_schema_version());
  EXPECT_TRUE(has_table(db, "sensor_runs"));
  EXPECT_TRUE(find_rig(db, "yang2020").has_value());
  migrate(db);  // idempotent
  EXPECT_EQ(schema_version(db), latest_schema_version());
}

TEST(Schema, RefusesAFileFromANewerSchemaAndLeavesItAlone) {
  DbTempDir dir;
  {
    Connection db(dir.file());
    db.exec("PRAGMA user_version = 99");
  }
  try {
    (void)open_database(dir.file());
    FAIL() << "no exception";
  } catch (const rigtwin::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.where(), dir.file());
    EXPECT_NE(what.find("99"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(latest_schema_version())), std::string::npos) << what;
    EXPECT_NE(what.find("newer"), std::string::npos) << what;
  }
  Connection db(dir.file(), OpenMode::read_only);
  EXPECT_EQ(schema_version(db), 99);  // never migrated down
  EXPECT_FALSE(has_table(db, "rigs"));
}

TEST(Schema, ReadOnlyOpenOfAnOldFileIsRefusedNotMigrated) {
  DbTempDir dir;
  { Connection db(dir.file()); }
  EXPECT_THROW((void)open_database(dir.file(), OpenMode::read_only), rigtwin::InputError);
}

TEST(Schema, ForeignKeysAreEnforced) {
  Connection db = open_database(":memory:");
  try {
    db.exec(
        "INSERT INTO experiments (rig_id, powder_id, container_id, powder_mass_kg, balance_resolution_kg, "
        "vibration_duration_s, carrying_table, created_at) VALUES (41, 42, 43, 0.1, 0, 0, 'top', 'now')");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT_FOREIGNKEY);
  }
  const auto rig = ensure_default_rig(db);
  Statement del = db.prepare("DELETE FROM rigs WHERE id = ?");
  del.bind(1, rig).run();  // cascades to its motors
  Statement motors = db.prepare("SELECT count(*) FROM rig_motors");
  motors.step();
  EXPECT_EQ(motors.column_int64(0), 0);
}

TEST(Schema, CheckConstraintsGuardUnits) {
  Connection db = open_database(":memory:");
  EXPECT_THROW(db.exec("INSERT INTO containers (name, inner_diameter_m, height_m) VALUES ('c', -0.05, 0.1)"), Error);
  EXPECT_THROW(db.exec("INSERT INTO sensor_runs (source_uri, channels, tick_resolution_s, status, started_at, "
                       "metadata_json) VALUES ('x', 'top.x', 1e-6, 'running', 'now', '{not json')"),
               Error);
}

TEST(Schema, UtcTimestampIsIso8601) {
  const auto t = utc_now_iso8601();
  ASSERT_EQ(t.size(), 24u) << t;
  EXPECT_EQ(t[4], '-');
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t.back(), 'Z');
}
