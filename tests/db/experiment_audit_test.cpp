// Edits and deletions of experiments keep an audit record (issue 18): the old value of every
// field changed, Eq. 8 recomputed as a fresh add would, a delete refused while a twin prediction
// or a calibration uses the experiment unless cascaded, and the record kept after the delete.
#include "rigtwin/db/experiment_audit.hpp"

#include <gtest/gtest.h>

#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;

namespace {

struct AuditLab {
  rigtwin::test::DbTempDir dir;
  Connection db = open_database(dir.file());
  std::int64_t powder = 0, experiment = 0;
  AuditLab() {
    Powder p;
    p.name = "iron30";
    p.material_key = "iron";
    p.psd_kind = PsdKind::gaussian;
    p.psd_mean_m = 30e-6;
    p.psd_std_m = 6e-6;
    powder = add_powder(db, p);
    add_container(db, Container{0, "jar30", 0.03, 0.06, 0.0, ""});
    add_container(db, Container{0, "jar32", 0.032, 0.06, 0.0, ""});
    experiment = add_experiment(db, input());
  }
  static ExperimentInput input() {
    ExperimentInput in;
    in.powder = "iron30";
    in.container = "jar30";
    in.powder_mass_kg = 0.12;
    in.vibration_duration_s = 30.0;
    in.operator_name = "A. Tester";
    in.heights_before_m = std::vector<double>(10, 0.052);
    in.heights_after_m = std::vector<double>(10, 0.046);
    return in;
  }
  std::int64_t count(const std::string& sql) {
    Statement st = db.prepare(sql);
    st.step();
    return st.column_int64(0);
  }
  std::int64_t prediction() {
    PredictionRecord r;
    r.experiment_id = experiment;
    r.content_hash = content_hash({"audit-test", std::to_string(experiment)});
    r.code_version = "0.1.0+gtest";
    r.extrapolated_to_s = 30.0;
    r.value = 0.55;
    r.u = 0.01;
    r.law = "stretched_exponential";
    r.replicas = 1;
    r.particles = 275;
    r.replica_rows = {{0, std::nullopt, 0.55, 0.01, "stretched_exponential", true, "{}"}};
    return insert_prediction(db, r);
  }
  std::int64_t calibration(std::int64_t prediction_id) {
    CalibrationRecord r;
    r.powder_id = powder;
    r.code_version = "0.1.0+gtest";
    r.parameters = {{"friction", "1", 0.05, 0.8, 0.41, 0.06, 0.35, 0.47, 0.30, 0.53}};
    r.experiments = {{experiment, 0.612, 0.004, 0.609, 0.006, 0.42}};
    r.prediction_ids = {prediction_id};
    return insert_calibration(db, r);
  }
};

}  // namespace

TEST(ExperimentAudit, AnEditRecordsEachChangedFieldsOldValueAndRecomputesEq8LikeAFreshAdd) {
  AuditLab lab;
  const Experiment before = get_experiment(lab.db, lab.experiment);
  ExperimentInput in = AuditLab::input();
  in.container = "jar32";
  in.powder_mass_kg = 0.1207;
  in.heights_after_m[3] = 0.0455;
  const EditResult r = update_experiment(lab.db, lab.experiment, in, "balance re-read; wrong jar noted");
  ASSERT_EQ(r.changes.size(), 3u);
  EXPECT_EQ(r.changes[0].field, "container");
  EXPECT_EQ(r.changes[0].old_value, "jar30");
  EXPECT_EQ(r.changes[0].new_value, "jar32");
  EXPECT_EQ(r.changes[1].field, "powder_mass_kg");
  EXPECT_EQ(r.changes[1].old_value, "0.12");
  EXPECT_EQ(r.changes[1].new_value, "0.1207");
  EXPECT_EQ(r.changes[2].field, "heights_after_m");
  EXPECT_NE(r.changes[2].new_value->find("0.0455"), std::string::npos);
  const Experiment after = get_experiment(lab.db, lab.experiment);
  EXPECT_EQ(after.created_at, before.created_at);  // the experiment's time is not the edit's
  const Experiment fresh = get_experiment(lab.db, add_experiment(lab.db, in));
  ASSERT_EQ(after.phases.size(), 2u);
  EXPECT_DOUBLE_EQ(after.phases[1].density.packing_density, fresh.phases[1].density.packing_density);
  EXPECT_DOUBLE_EQ(after.phases[1].density.standard_uncertainty, fresh.phases[1].density.standard_uncertainty);
  EXPECT_NE(after.phases[1].density.packing_density, before.phases[1].density.packing_density);
  const auto h = experiment_history(lab.db, lab.experiment);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].reason, "balance re-read; wrong jar noted");
  EXPECT_EQ(h[0].action, "edit");
}

TEST(ExperimentAudit, AnEditThatChangesNothingWritesNothingAndABadEditLeavesTheOldValues) {
  AuditLab lab;
  EXPECT_TRUE(update_experiment(lab.db, lab.experiment, AuditLab::input(), "no-op").changes.empty());
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiment_audit"), 0);
  ExperimentInput in = AuditLab::input();
  in.powder_mass_kg = 0.2;
  in.heights_after_m[0] = 0.2;  // taller than the jar
  try {
    (void)update_experiment(lab.db, lab.experiment, in, "typo");
    FAIL() << "no error";
  } catch (const rigtwin::InputError& e) {
    EXPECT_EQ(e.where(), "heights_after_m[0]");
  }
  EXPECT_DOUBLE_EQ(get_experiment(lab.db, lab.experiment).powder_mass_kg, 0.12);
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiment_audit"), 0);
  EXPECT_THROW((void)update_experiment(lab.db, 999, in, "x"), rigtwin::InputError);
}

TEST(ExperimentAudit, DeleteIsRefusedWhileATwinPredictionOrCalibrationUsesItUnlessCascaded) {
  AuditLab lab;
  const std::int64_t pred = lab.prediction();
  const std::int64_t cal = lab.calibration(pred);
  lab.db.exec("INSERT INTO sensor_runs (experiment_id, source_uri, channels, tick_resolution_s, status, started_at) "
              "VALUES (" + std::to_string(lab.experiment) + ", 'virtual:', 'top.x', 1e-6, 'complete', '2026-12-01')");
  const auto d = experiment_dependents(lab.db, lab.experiment);
  EXPECT_EQ(d.twin_predictions, std::vector<std::int64_t>{pred});
  EXPECT_EQ(d.calibrations, std::vector<std::int64_t>{cal});
  EXPECT_EQ(d.sensor_runs.size(), 1u);
  try {
    (void)delete_experiment(lab.db, lab.experiment, DeletePolicy::refuse, "mistake");
    FAIL() << "no error";
  } catch (const rigtwin::InputError& e) {
    EXPECT_EQ(e.where(), "cascade");
    EXPECT_NE(std::string(e.what()).find("twin predictions " + std::to_string(pred)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("calibrations " + std::to_string(cal)), std::string::npos) << e.what();
  }
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiments"), 1);
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiment_audit"), 0);

  const DeleteResult r = delete_experiment(lab.db, lab.experiment, DeletePolicy::cascade, "wrong powder lot");
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiments"), 0);
  EXPECT_EQ(lab.count("SELECT count(*) FROM height_readings"), 0);
  EXPECT_EQ(lab.count("SELECT count(*) FROM twin_predictions"), 0);
  EXPECT_EQ(lab.count("SELECT count(*) FROM twin_calibrations"), 0);
  EXPECT_EQ(lab.count("SELECT count(*) FROM twin_calibration_experiments"), 0);
  // The sensor run is the lab's own data: kept, unlinked.
  EXPECT_EQ(lab.count("SELECT count(*) FROM sensor_runs WHERE experiment_id IS NULL"), 1);
  // Every value it had is in the audit, after the delete.
  const auto h = experiment_history(lab.db, lab.experiment);
  ASSERT_GE(h.size(), 17u);
  bool mass = false, heights = false, removed = false;
  for (const auto& e : h) {
    EXPECT_EQ(e.action, "delete");
    EXPECT_EQ(e.reason, "wrong powder lot");
    mass |= e.field == "powder_mass_kg" && e.old_value == "0.12";
    heights |= e.field == "heights_before_m" && e.old_value->find("0.052;0.052") == 0;
    removed |= e.field == "deleted_with_it" && e.old_value->find("calibration " + std::to_string(cal)) != std::string::npos;
    EXPECT_FALSE(e.new_value.has_value());
  }
  EXPECT_TRUE(mass && heights && removed);
  EXPECT_EQ(r.record.size(), h.size());
}

TEST(ExperimentAudit, AnUnusedExperimentIsDeletedWithoutCascade) {
  AuditLab lab;
  const DeleteResult r = delete_experiment(lab.db, lab.experiment, DeletePolicy::refuse, "duplicate entry");
  EXPECT_FALSE(r.dependents.used_by_twin());
  EXPECT_EQ(lab.count("SELECT count(*) FROM experiments"), 0);
  EXPECT_THROW((void)delete_experiment(lab.db, lab.experiment, DeletePolicy::refuse, "again"), rigtwin::InputError);
}
