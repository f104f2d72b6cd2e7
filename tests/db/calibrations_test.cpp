// Calibration records (db/calibrations.hpp) on real SQLite files: a record round-trips with its
// parameters, experiments and predictions; one active calibration per powder (a new active one
// retires the old, activate switches back); bad records name the field and write nothing; a file
// of schema 7 migrates to 8 with its rows kept.
#include <gtest/gtest.h>

#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

namespace rigtwin::db {
namespace {

using test::DbTempDir;

struct CalibrationStore {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  std::int64_t powder = 0, experiment = 0;
  CalibrationStore() {
    Powder p;
    p.name = "iron30";
    p.material_key = "iron";
    p.psd_kind = PsdKind::gaussian;
    p.psd_mean_m = 30e-6;
    p.psd_std_m = 6e-6;
    powder = add_powder(db, p);
    add_container(db, Container{0, "jar30", 0.03, 0.06, 0.0, ""});
    ExperimentInput in;
    in.powder = "iron30";
    in.container = "jar30";
    in.powder_mass_kg = 0.12;
    in.vibration_duration_s = 30.0;
    in.heights_before_m = std::vector<double>(10, 0.052);
    in.heights_after_m = std::vector<double>(10, 0.046);
    experiment = add_experiment(db, in);
  }
  [[nodiscard]] CalibrationRecord sample() const {
    CalibrationRecord r;
    r.powder_id = powder;
    r.code_version = "0.1.0+gtest";
    r.parameters = {{"friction", "1", 0.05, 0.8, 0.41, 0.06, 0.35, 0.47, 0.30, 0.53},
                    {"surface_energy", "J/m2", 0.0, 1e-3, 2e-4, 1e-4, 1e-4, 3e-4, 2e-5, 4.5e-4}};
    r.experiments = {{experiment, 0.612, 0.004, 0.609, 0.006, 0.42}};
    r.summary_json = R"({"correlation":[[1,-0.3],[-0.3,1]]})";
    return r;
  }
  std::int64_t rows() {
    Statement st = db.prepare(
        "SELECT (SELECT count(*) FROM twin_calibrations) + (SELECT count(*) FROM twin_calibration_parameters) + "
        "(SELECT count(*) FROM twin_calibration_experiments)");
    st.step();
    return st.column_int64(0);
  }
};

TEST(Calibrations, RoundTripWithParametersAndExperiments) {
  CalibrationStore s;
  const std::int64_t id = insert_calibration(s.db, s.sample());
  const CalibrationRecord r = get_calibration(s.db, id);
  EXPECT_EQ(r.powder_id, s.powder);
  EXPECT_TRUE(r.active);
  ASSERT_EQ(r.parameters.size(), 2U);
  EXPECT_EQ(r.parameters[0].name, "friction");  // in the order given
  EXPECT_DOUBLE_EQ(r.parameters[0].mean, 0.41);
  EXPECT_DOUBLE_EQ(r.parameters[1].ci95_hi, 4.5e-4);
  EXPECT_EQ(r.parameters[1].unit, "J/m2");
  ASSERT_EQ(r.experiments.size(), 1U);
  EXPECT_DOUBLE_EQ(r.experiments[0].residual_z, 0.42);
  EXPECT_FALSE(r.created_at.empty());
  EXPECT_EQ(r.summary_json, s.sample().summary_json);
}

TEST(Calibrations, OneActivePerPowderAndActivateSwitchesBack) {
  CalibrationStore s;
  const std::int64_t first = insert_calibration(s.db, s.sample());
  CalibrationRecord second = s.sample();
  second.parameters[0].mean = 0.5;
  const std::int64_t id2 = insert_calibration(s.db, second);
  ASSERT_TRUE(active_calibration(s.db, s.powder).has_value());
  EXPECT_EQ(active_calibration(s.db, s.powder)->id, id2);
  EXPECT_FALSE(get_calibration(s.db, first).active);
  activate_calibration(s.db, first);
  EXPECT_EQ(active_calibration(s.db, s.powder)->id, first);
  EXPECT_EQ(list_calibrations(s.db, s.powder).size(), 2U);
  // The partial unique index refuses a second active row written behind the API's back.
  EXPECT_THROW(s.db.exec("UPDATE twin_calibrations SET active = 1"), Error);
}

TEST(Calibrations, BadRecordsNameTheFieldAndWriteNothing) {
  CalibrationStore s;
  auto field_of = [&](const CalibrationRecord& r) -> std::string {
    try {
      (void)insert_calibration(s.db, r);
    } catch (const InputError& e) {
      return e.where();
    }
    return "(no error)";
  };
  CalibrationRecord r = s.sample();
  r.parameters[1].name = "stickiness";
  EXPECT_EQ(field_of(r), "parameters[1].name");
  r = s.sample();
  r.parameters[0].prior_hi = r.parameters[0].prior_lo;
  EXPECT_EQ(field_of(r), "parameters[0].prior");
  r = s.sample();
  r.parameters[0].sd = -1.0;
  EXPECT_EQ(field_of(r), "parameters[0].sd");
  r = s.sample();
  r.experiments[0].experiment_id = 999;
  EXPECT_EQ(field_of(r), "experiments[0].experiment_id");
  r = s.sample();
  r.prediction_ids = {77};
  EXPECT_EQ(field_of(r), "prediction_ids");
  r = s.sample();
  r.powder_id = 55;
  EXPECT_EQ(field_of(r), "powder_id");
  r = s.sample();
  r.summary_json = "{not json";
  EXPECT_EQ(field_of(r), "summary_json");
  r = s.sample();
  r.experiments.clear();
  EXPECT_EQ(field_of(r), "experiments");
  EXPECT_EQ(s.rows(), 0);
  try {
    (void)get_calibration(s.db, 3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "calibration");
  }
}

TEST(Calibrations, SchemaSevenMigratesWithItsRowsKept) {
  DbTempDir dir;
  {
    Connection db(dir.file(), OpenMode::read_write_create);
    migrate(db, 7);
    EXPECT_EQ(schema_version(db), 7);
    Powder p;
    p.name = "old";
    p.material_key = "316L";
    p.psd_kind = PsdKind::mono;
    p.psd_diameter_m = 30e-6;
    add_powder(db, p);
  }
  Connection db = open_database(dir.file());
  EXPECT_EQ(schema_version(db), latest_schema_version());
  EXPECT_GE(latest_schema_version(), 8);
  ASSERT_TRUE(find_powder(db, "old").has_value());
  EXPECT_TRUE(list_calibrations(db).empty());
}

}  // namespace
}  // namespace rigtwin::db
