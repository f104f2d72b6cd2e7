// A rig's records (issue 18): dated eccentric calibrations with history and the one valid at a
// date, sensor records superseding each other, motor nameplates, and the migration of a file whose
// eccentric calibration had no date.
#include "rigtwin/db/rig_records.hpp"

#include <gtest/gtest.h>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::InputError;
using rigtwin::test::DbTempDir;

namespace {

std::int64_t rig_table_rows(Connection& db, const std::string& table) {
  Statement st = db.prepare("SELECT count(*) FROM " + table);  // our own table names
  st.step();
  return st.column_int64(0);
}

bool has_table_named(Connection& db, const char* name) {
  Statement st = db.prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  st.bind(1, name);
  return st.step();
}

/// The newest schema version without the rig-records tables (robust to the migration's index).
int version_before_rig_records() {
  for (int v = latest_schema_version(); v > 0; --v) {
    DbTempDir d;
    Connection db(d.file());
    migrate(db, v);
    if (!has_table_named(db, "eccentric_calibrations")) return v;
  }
  return 0;
}

std::int64_t lab_rig(Connection& db) {
  Rig rig;
  rig.name = "lab";
  return add_rig(db, rig);
}

EccentricCalibrationInput x_calibration(const std::string& date, double amplitude_at_100_m) {
  EccentricCalibrationInput in;
  in.rig = "lab";
  in.axis = 'x';
  in.calibrated_on = date;
  in.points = {{0.0, 0.0, 2.0}, {100.0, amplitude_at_100_m, 2.0}};
  return in;
}

}  // namespace

TEST(RigRecords, TheCalibrationValidAtADateIsTheNewestDatedOnOrBeforeIt) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const std::int64_t rig = lab_rig(db);
  const auto first = add_eccentric_calibration(db, x_calibration("2020-01-01", 1e-3));
  const auto second = add_eccentric_calibration(db, x_calibration("2022-01-01", 2e-3));
  EXPECT_FALSE(eccentric_calibration_at(db, rig, 'x', "2019-12-31T23:59:59.999Z").has_value());
  EXPECT_EQ(eccentric_calibration_at(db, rig, 'x', "2021-06-01T12:00:00.000Z")->id, first);
  EXPECT_EQ(eccentric_calibration_at(db, rig, 'x', "2022-01-01T00:00:00.000Z")->id, second);  // on its date
  EXPECT_EQ(eccentric_calibration_at(db, rig, 'x', "2030-01-01")->id, second);
  EXPECT_FALSE(eccentric_calibration_at(db, rig, 'y', "2030-01-01").has_value());
  // Interpolated in the one valid then: setting 50 gives 0.5 mm in 2021, 1 mm after 2022.
  EXPECT_DOUBLE_EQ(eccentric_calibration_at(db, rig, 'x', "2021-06-01")->table().amplitude_m(50, rigtwin::model::Axis::x),
                   0.5e-3);
  EXPECT_DOUBLE_EQ(eccentric_calibration_at(db, rig, 'x', "2023-06-01")->table().amplitude_m(50, rigtwin::model::Axis::x),
                   1e-3);
  // A re-calibration on the same day: the later entry wins; history keeps all three.
  const auto third = add_eccentric_calibration(db, x_calibration("2022-01-01", 3e-3));
  EXPECT_EQ(eccentric_calibration_at(db, rig, 'x', "2022-01-01")->id, third);
  const auto history = list_eccentric_calibrations(db, rig);
  ASSERT_EQ(history.size(), 3U);
  EXPECT_EQ(history[0].id, first);
  EXPECT_EQ(history[0].calibrated_on.value_or(""), "2020-01-01");
  EXPECT_EQ(history[0].points.at(1).amplitude_m, 1e-3);  // never rewritten
  // find_rig's points: the newest calibration.
  const Rig r = *find_rig(db, "lab");
  ASSERT_EQ(r.calibration.size(), 2U);
  EXPECT_EQ(r.calibration[1].amplitude_m, 3e-3);
}

TEST(RigRecords, AnUndatedCalibrationIsValidFromTheStartUntilADatedOne) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  Rig rig;
  rig.name = "lab";
  rig.calibration = {{'x', 0.0, 0.0, 1.0}, {'x', 100.0, 0.8e-3, 1.0}};
  const std::int64_t id = add_rig(db, rig);
  const auto undated = eccentric_calibration_at(db, id, 'x', "1999-01-01");
  ASSERT_TRUE(undated.has_value());
  EXPECT_FALSE(undated->calibrated_on.has_value());
  const auto dated = add_eccentric_calibration(db, x_calibration("2024-03-01", 1e-3));
  EXPECT_EQ(eccentric_calibration_at(db, id, 'x', "2024-02-29")->id, undated->id);
  EXPECT_EQ(eccentric_calibration_at(db, id, 'x', "2024-03-01")->id, dated);
}

TEST(RigRecords, BadCalibrationsAreRefusedNamingTheFieldAndStoreNothing) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  lab_rig(db);
  auto expect_refused = [&](EccentricCalibrationInput in, const std::string& where) {
    try {
      (void)add_eccentric_calibration(db, in);
      ADD_FAILURE() << "accepted; expected an error on " << where;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where) << e.what();
    }
  };
  auto twice = x_calibration("2020-01-01", 1e-3);
  twice.points.push_back({100.0, 1e-3, 2.0});
  expect_refused(twice, "points[2]");
  expect_refused(x_calibration("2021-02-29", 1e-3), "calibrated_on");  // not a leap year
  expect_refused(x_calibration("21-02-01", 1e-3), "calibrated_on");
  auto negative = x_calibration("2020-01-01", -1e-3);
  expect_refused(negative, "points[1]");
  auto unknown = x_calibration("2020-01-01", 1e-3);
  unknown.rig = "nope";
  expect_refused(unknown, "rig");
  auto axis = x_calibration("2020-01-01", 1e-3);
  axis.axis = 'w';
  expect_refused(axis, "axis");
  EXPECT_EQ(rig_table_rows(db, "eccentric_calibrations"), 0);
  EXPECT_EQ(rig_table_rows(db, "eccentric_calibration_points"), 0);
}

TEST(RigRecords, ANewSensorRecordSupersedesTheChannelsPreviousOneWhichStays) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const std::int64_t rig = lab_rig(db);
  SensorRecordInput in;
  in.rig = "lab";
  in.channel = "top.x";
  in.model = "LK-G5001";
  in.serial = "A1";
  in.gain = 1.01;
  in.offset_m = -2e-5;
  in.unit = "mm";
  in.calibrated_on = "2025-01-10";
  const auto old_x = add_sensor_record(db, in);
  in.channel = "top.y";
  const auto y = add_sensor_record(db, in);
  in.channel = "top.x";
  in.gain = 0.99;
  in.calibrated_on = "2025-06-10";
  const auto new_x = add_sensor_record(db, in);
  const auto current = current_sensor_records(db, rig);
  ASSERT_EQ(current.size(), 2U);
  EXPECT_EQ(current[0].id, new_x);
  EXPECT_EQ(current[0].gain, 0.99);
  EXPECT_EQ(current[1].id, y);
  const auto all = list_sensor_records(db);
  ASSERT_EQ(all.size(), 3U);
  EXPECT_EQ(all[0].id, old_x);
  EXPECT_FALSE(all[0].current);
  EXPECT_EQ(all[0].gain, 1.01);
  EXPECT_EQ(all[0].offset_m, -2e-5);
  EXPECT_EQ(all[0].rig_name, "lab");

  auto refused = [&](SensorRecordInput bad, const std::string& where) {
    try {
      (void)add_sensor_record(db, bad);
      ADD_FAILURE() << "accepted; expected an error on " << where;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where) << e.what();
    }
  };
  SensorRecordInput no_unit = in;
  no_unit.unit.clear();
  refused(no_unit, "unit");
  SensorRecordInput zero = in;
  zero.gain = 0.0;
  refused(zero, "gain");
  SensorRecordInput date = in;
  date.calibrated_on = "2025-13-01";
  refused(date, "calibrated_on");
  SensorRecordInput rigless = in;
  rigless.rig = "other";
  refused(rigless, "rig");
  EXPECT_EQ(rig_table_rows(db, "sensor_records"), 3);
}

TEST(RigRecords, SetMotorReplacesTheAxissNameplate) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  lab_rig(db);
  set_rig_motor(db, "lab", {'x', 2880.0, 50.0, "first"});
  set_rig_motor(db, "lab", {'x', 1440.0, 50.0, "4-pole"});
  set_rig_motor(db, "lab", {'z', 2900.0, 50.0, ""});
  const Rig r = *find_rig(db, "lab");
  ASSERT_EQ(r.motors.size(), 2U);
  EXPECT_EQ(r.motors[0].rated_speed_rpm, 1440.0);
  EXPECT_EQ(r.motors[0].note, "4-pole");
  EXPECT_EQ(r.motors[1].axis, 'z');
  EXPECT_THROW(set_rig_motor(db, "lab", {'x', -1.0, 50.0, ""}), InputError);
  EXPECT_EQ(find_rig(db, "lab")->motors[0].rated_speed_rpm, 1440.0);
}

TEST(RigRecords, AnOldFilesUndatedCalibrationMigratesAsOneCalibrationPerAxis) {
  DbTempDir dir;
  const int old_version = version_before_rig_records();
  ASSERT_GT(old_version, 0);
  {
    Connection db(dir.file());
    migrate(db, old_version);
    // What add_rig wrote before calibrations had dates.
    db.exec("INSERT INTO rigs (id, name) VALUES (7, 'old')");
    db.exec("INSERT INTO eccentric_calibration VALUES (7, 'x', 0, 0, 2), (7, 'x', 100, 0.001, 2), "
            "(7, 'z', 0, 0, 2), (7, 'z', 50, 0.0004, 2), (7, 'z', 100, 0.0009, 2)");
  }
  Connection db = open_database(dir.file());
  EXPECT_EQ(schema_version(db), latest_schema_version());
  const auto history = list_eccentric_calibrations(db, 7);
  ASSERT_EQ(history.size(), 2U);
  EXPECT_EQ(history[0].axis, 'x');
  EXPECT_FALSE(history[0].calibrated_on.has_value());
  EXPECT_NE(history[0].note.find("date unknown"), std::string::npos) << history[0].note;
  ASSERT_EQ(history[1].points.size(), 3U);
  EXPECT_EQ(history[1].points[1].setting, 50.0);
  EXPECT_EQ(history[1].points[1].amplitude_m, 0.0004);
  EXPECT_EQ(history[1].points[1].reference_load_kg, 2.0);
  // The same amplitudes as before, at any experiment's date.
  const auto z = eccentric_calibration_at(db, 7, 'z', "2026-12-01T10:00:00.000Z");
  ASSERT_TRUE(z.has_value());
  EXPECT_DOUBLE_EQ(z->table().amplitude_m(75, rigtwin::model::Axis::z), 0.00065);
  const Rig r = *find_rig(db, "old");
  EXPECT_EQ(r.calibration.size(), 5U);
  Statement ic = db.prepare("PRAGMA foreign_key_check");
  EXPECT_FALSE(ic.step());
}
