// The pandas views (migration "views for pandas", docs/schema.md "Views"): each row agrees with
// what the library reads through its own queries, missing phases are NULL, and the sensor-run
// summary counts and times the samples as load_sensor_run does.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/table_export.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

void add_views_lab(Connection& db) {
  ensure_default_rig(db);
  Powder p;
  p.name = "steel30";
  p.material_key = "316L";
  p.particle_density_kg_m3 = 7980.0;
  p.psd_kind = PsdKind::gaussian;
  p.psd_mean_m = 30e-6;
  p.psd_std_m = 6e-6;
  add_powder(db, p);
  Container c;
  c.name = "c30";
  c.inner_diameter_m = 30e-3;
  c.height_m = 60e-3;
  add_container(db, c);
}

ExperimentInput views_experiment(bool with_after) {
  ExperimentInput in;
  in.powder = "steel30";
  in.container = "c30";
  in.powder_mass_kg = 0.0605;
  in.inverter_frequency_hz = {30.0, 0.0, 25.0};
  in.eccentric_setting = {40.0, 0.0, 20.0};
  in.vibration_duration_s = 60.0;
  in.operator_name = "ana";
  for (int i = 0; i < 10; ++i) {
    in.heights_before_m.push_back(20e-3 + 1e-5 * i);
    if (with_after) in.heights_after_m.push_back(18e-3 + 1e-5 * i);
  }
  return in;
}

}  // namespace

TEST(Views, ExperimentsViewMatchesTheStoredExperimentAndLeavesAMissingPhaseNull) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  add_views_lab(db);
  const auto full = add_experiment(db, views_experiment(true));
  const auto before_only = add_experiment(db, views_experiment(false));
  const Experiment e = get_experiment(db, full);
  ASSERT_EQ(e.phases.size(), 2u);

  Statement st = db.prepare(
      "SELECT experiment_id, rig, powder, container, powder_mass_kg, inverter_frequency_x_hz, eccentric_setting_z, "
      "vibration_duration_s, operator, packing_density_before, packing_density_before_u, packing_density_after, "
      "packing_density_after_u, mean_height_after_m, packing_density_gain, container_inner_diameter_m "
      "FROM experiments_view ORDER BY experiment_id");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), full);
  EXPECT_EQ(st.column_text(1), "yang2020");
  EXPECT_EQ(st.column_text(2), "steel30");
  EXPECT_EQ(st.column_text(3), "c30");
  EXPECT_DOUBLE_EQ(st.column_double(4), 0.0605);
  EXPECT_DOUBLE_EQ(st.column_double(5), 30.0);
  EXPECT_DOUBLE_EQ(st.column_double(6), 20.0);
  EXPECT_DOUBLE_EQ(st.column_double(7), 60.0);
  EXPECT_EQ(st.column_text(8), "ana");
  EXPECT_EQ(st.column_double(9), e.phases[0].density.packing_density);  // the stored value, bit for bit
  EXPECT_EQ(st.column_double(10), e.phases[0].density.standard_uncertainty);
  EXPECT_EQ(st.column_double(11), e.phases[1].density.packing_density);
  EXPECT_EQ(st.column_double(12), e.phases[1].density.standard_uncertainty);
  EXPECT_EQ(st.column_double(13), e.phases[1].density.mean_height_m);
  EXPECT_DOUBLE_EQ(st.column_double(14), e.phases[1].density.packing_density - e.phases[0].density.packing_density);
  EXPECT_GT(st.column_double(14), 0.0);  // the bed got lower: denser
  EXPECT_DOUBLE_EQ(st.column_double(15), 30e-3);
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), before_only);
  EXPECT_FALSE(st.is_null(9));
  EXPECT_TRUE(st.is_null(11));
  EXPECT_TRUE(st.is_null(14));
  EXPECT_FALSE(st.step());

  Statement h = db.prepare(
      "SELECT count(*), min(height_m), max(height_m) FROM height_readings_view WHERE experiment_id = ? AND phase = 'after'");
  h.bind(1, full);
  ASSERT_TRUE(h.step());
  EXPECT_EQ(h.column_int64(0), 10);
  EXPECT_DOUBLE_EQ(h.column_double(1), 18e-3);
  EXPECT_DOUBLE_EQ(h.column_double(2), 18e-3 + 9e-5);
}

TEST(Views, SensorRunsViewCountsAndTimesTheSamples) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  SensorRunInfo info;
  info.source_uri = "virtual:";
  info.channels = {"top.x", "top.z", "middle.y"};
  info.tick_resolution_s = 1e-4;
  std::int64_t run = 0;
  {
    SensorRunWriter w(db, info);
    run = w.run_id();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::int64_t t = 5; t < 105; ++t) {
      const double v[3] = {1e-4 * static_cast<double>(t), t == 50 ? nan : 2e-4, -1e-4};
      w.append(t, v);
    }
    w.event(50, "dropout", "top.z blanked");
    w.finish(RunStatus::complete);
  }
  const SensorRunData data = load_sensor_run(db, run);
  Statement st = db.prepare(
      "SELECT run_id, channels, channel_count, status, sample_count, first_time_s, last_time_s, event_count, "
      "quarantined_count, tick_resolution_s FROM sensor_runs_view");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), run);
  EXPECT_EQ(st.column_text(1), "top.x,top.z,middle.y");
  EXPECT_EQ(st.column_int64(2), 3);
  EXPECT_EQ(st.column_text(3), "complete");
  EXPECT_EQ(st.column_int64(4), static_cast<std::int64_t>(data.ticks.size()));
  EXPECT_EQ(st.column_double(5), data.times_s().front());  // the same tick x resolution product
  EXPECT_EQ(st.column_double(6), data.times_s().back());
  EXPECT_EQ(st.column_int64(7), 1);
  EXPECT_EQ(st.column_int64(8), 0);
  EXPECT_DOUBLE_EQ(st.column_double(9), 1e-4);
  EXPECT_FALSE(st.step());

  Statement ev = db.prepare("SELECT time_s, kind FROM sensor_events_view WHERE run_id = ?");
  ev.bind(1, run);
  ASSERT_TRUE(ev.step());
  EXPECT_DOUBLE_EQ(ev.column_double(0), 50 * 1e-4);
  EXPECT_EQ(ev.column_text(1), "dropout");
}

TEST(Views, SimulationsViewSpreadsTheMotionPerAxis) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  add_views_lab(db);
  SimulationRecord r;
  r.kind = SimulationKind::sweep;
  r.series_name = "grid";
  r.powder_id = find_powder(db, "steel30")->id;
  r.scene_text = "[scene]\n";
  r.code_version = "test";
  r.dt_s = 2e-6;
  r.particle_count = 150;
  r.motion = {{'z', 0.3e-3, 25.0, 0.5}, {'x', 0.1e-3, 20.0, 0.0}};
  r.results = {{"packing_density_bulk_eq8", 0.61, ""}, {"bed_height_m", 4e-3, "m"}};
  r.series = {{"kinetic_energy_j", {0.0, 0.1}, {1e-9, 2e-9}}};
  const auto id = insert_simulation(db, r);
  Statement st = db.prepare(
      "SELECT simulation_id, kind, powder, container, amplitude_x_m, frequency_z_hz, phase_z_rad, amplitude_y_m, "
      "packing_density_bulk_eq8, particle_count FROM simulations_view");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), id);
  EXPECT_EQ(st.column_text(1), "sweep");
  EXPECT_EQ(st.column_text(2), "steel30");
  EXPECT_TRUE(st.is_null(3));  // no container given
  EXPECT_DOUBLE_EQ(st.column_double(4), 0.1e-3);
  EXPECT_DOUBLE_EQ(st.column_double(5), 25.0);
  EXPECT_DOUBLE_EQ(st.column_double(6), 0.5);
  EXPECT_TRUE(st.is_null(7));  // y did not move
  EXPECT_DOUBLE_EQ(st.column_double(8), 0.61);
  EXPECT_EQ(st.column_int64(9), 150);
  Statement k = db.prepare("SELECT count(*), sum(value) FROM simulation_series_view WHERE name = 'kinetic_energy_j'");
  ASSERT_TRUE(k.step());
  EXPECT_EQ(k.column_int64(0), 2);
  EXPECT_DOUBLE_EQ(k.column_double(1), 3e-9);
  Statement u = db.prepare("SELECT unit FROM simulation_results_view WHERE key = 'bed_height_m'");
  ASSERT_TRUE(u.step());
  EXPECT_EQ(u.column_text(0), "m");
}

TEST(Views, ExportTableWritesAViewAsCsv) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  add_views_lab(db);
  add_experiment(db, views_experiment(false));
  std::ostringstream out;
  export_table_csv(db, "experiments_view", out);
  const std::string csv = out.str();
  EXPECT_EQ(csv.rfind("experiment_id,rig,powder,container,powder_mass_kg,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n1,yang2020,steel30,c30,0.0605,"), std::string::npos) << csv;
}
