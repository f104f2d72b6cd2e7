// Simulations API (db/simulations.hpp) on real SQLite files: a full record round-trips (scene,
// code version, motion, results with units, NaN as NULL, series), the content hash makes a
// repeated insert return the stored id, bad records write nothing, settled beds are replaced by
// scene hash, and the CSV exports carry units. Migration: a version-4 file gains the v5 tables.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/table_export.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

namespace rigtwin::db {
namespace {

using test::DbTempDir;

std::int64_t count_rows(Connection& db, const char* table) {
  Statement st = db.prepare(std::string("SELECT count(*) FROM ") + table);
  st.step();
  return st.column_int64(0);
}

std::pair<std::int64_t, std::int64_t> add_powder_and_container(Connection& db) {
  Powder p;
  p.name = "steel";
  p.material_key = "316L";
  p.particle_density_kg_m3 = 7980.0;
  p.psd_kind = PsdKind::mono;
  p.psd_diameter_m = 300e-6;
  Container c;
  c.name = "c30";
  c.inner_diameter_m = 30e-3;
  c.height_m = 100e-3;
  return {add_powder(db, p), add_container(db, c)};
}

SimulationRecord sample_record(std::int64_t powder, std::int64_t container) {
  SimulationRecord r;
  r.kind = SimulationKind::sweep;
  r.powder_id = powder;
  r.container_id = container;
  r.series_name = "grid 1";
  r.content_hash = content_hash({"sweep", "scene", "0.1.0"});
  r.scene_text = "[scene]\nname = \"x\"\n";
  r.code_version = "0.1.0+gtest";
  r.seed = 7;
  r.threads = 2;
  r.dt_s = 2e-6;
  r.wall_s = 12.5;
  r.physics_json = R"({"terms":[{"term":"adhesion","active":false}]})";
  r.particle_count = 640;
  r.output_dir = "twin/runs/abc";
  r.motion = {{'x', 0.3e-3, 20.0, 0.1}, {'z', 0.3e-3, 20.0, -0.2}};
  r.results = {{"packing_density_a", 0.61, ""},
               {"packing_density_c", std::numeric_limits<double>::quiet_NaN(), ""},
               {"bed_height_m", 0.42e-3, "m"}};
  r.series = {{"packing_density_bulk_eq8", {0.0, 0.05, 0.1}, {0.55, 0.57, 0.58}},
              {"kinetic_energy_j", {0.0, 0.05}, {1e-9, std::numeric_limits<double>::quiet_NaN()}}};
  return r;
}

TEST(Simulations, RecordRoundTripsWithMotionResultsAndSeries) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const auto [p, c] = add_powder_and_container(db);
  const SimulationRecord in = sample_record(p, c);
  const std::int64_t id = insert_simulation(db, in);
  const SimulationRecord out = get_simulation(db, id);
  EXPECT_EQ(out.kind, SimulationKind::sweep);
  EXPECT_EQ(out.series_name, "grid 1");
  EXPECT_EQ(out.content_hash, in.content_hash);
  EXPECT_EQ(out.scene_text, in.scene_text);
  EXPECT_EQ(out.code_version, in.code_version);
  EXPECT_EQ(out.seed, 7);
  EXPECT_EQ(out.threads, 2);
  EXPECT_DOUBLE_EQ(out.dt_s, 2e-6);
  EXPECT_DOUBLE_EQ(out.wall_s, 12.5);
  EXPECT_EQ(out.particle_count, 640);
  EXPECT_EQ(out.output_dir, "twin/runs/abc");
  EXPECT_EQ(out.powder_id, p);
  EXPECT_FALSE(out.experiment_id.has_value());
  ASSERT_EQ(out.motion.size(), 2u);
  EXPECT_EQ(out.motion[1].axis, 'z');
  EXPECT_DOUBLE_EQ(out.motion[1].phase_rad, -0.2);
  EXPECT_DOUBLE_EQ(*out.result("packing_density_a"), 0.61);
  EXPECT_FALSE(out.result("packing_density_c").has_value());  // NaN stored as NULL
  EXPECT_FALSE(out.result("absent").has_value());
  ASSERT_EQ(out.series.size(), 2u);
  EXPECT_EQ(out.series[0].name, "kinetic_energy_j");  // by name
  EXPECT_TRUE(std::isnan(out.series[0].values[1]));
  EXPECT_EQ(out.series[1].values, (std::vector<double>{0.55, 0.57, 0.58}));
  EXPECT_FALSE(out.created_at.empty());
  EXPECT_EQ(find_simulation_by_hash(db, in.content_hash), id);

  SimulationFilter f;
  f.series_name = "grid 1";
  EXPECT_EQ(list_simulations(db, f).size(), 1u);
  f.series_name = "other";
  EXPECT_TRUE(list_simulations(db, f).empty());
  f = {};
  f.kind = SimulationKind::twin;
  EXPECT_TRUE(list_simulations(db, f).empty());
}

TEST(Simulations, SameContentHashIsStoredOnce) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const auto [p, c] = add_powder_and_container(db);
  const std::int64_t a = insert_simulation(db, sample_record(p, c));
  const std::int64_t b = insert_simulation(db, sample_record(p, c));
  EXPECT_EQ(a, b);
  EXPECT_EQ(count_rows(db, "simulations"), 1);
  EXPECT_EQ(count_rows(db, "simulation_series"), 5);
}

TEST(Simulations, BadRecordsWriteNothing) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const auto [p, c] = add_powder_and_container(db);
  auto expect_refused = [&](SimulationRecord r, const std::string& field) {
    try {
      (void)insert_simulation(db, r);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    for (const char* t : {"simulations", "simulation_results", "simulation_series", "simulation_motion"})
      EXPECT_EQ(count_rows(db, t), 0) << t;
  };
  SimulationRecord r = sample_record(p, c);
  r.dt_s = std::numeric_limits<double>::quiet_NaN();
  expect_refused(r, "dt_s");
  r = sample_record(p, c);
  r.series[0].values.pop_back();
  expect_refused(r, "series.packing_density_bulk_eq8");
  r = sample_record(p, c);
  r.experiment_id = 99;
  expect_refused(r, "experiment_id");
  r = sample_record(p, c);
  r.motion.push_back({'x', 1e-3, 10.0, 0.0});
  expect_refused(r, "motion.axis");
  r = sample_record(p, c);
  r.motion[0].frequency_hz = 0.0;
  expect_refused(r, "motion.x.frequency_hz");
  EXPECT_THROW((void)get_simulation(db, 5), InputError);
}

TEST(Simulations, SettledBedIsReplacedBySceneHashAndFilesHash) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const auto [p, c] = add_powder_and_container(db);
  const auto ckpt = dir.path / "bed.ckpt";
  std::ofstream(ckpt) << "checkpoint bytes";
  const std::string h1 = file_content_hash(ckpt);
  EXPECT_EQ(h1.size(), 16u);
  std::ofstream(ckpt) << "other bytes";
  EXPECT_NE(file_content_hash(ckpt), h1);
  EXPECT_THROW((void)file_content_hash(dir.path / "missing"), InputError);
  EXPECT_NE(content_hash({"a", "b"}), content_hash({"ab"}));  // parts are separated

  SettledBed b;
  b.scene_hash = "s1";
  b.powder_id = p;
  b.container_id = c;
  b.checkpoint_path = "twin/beds/s1/settled.ckpt";
  b.checkpoint_hash = h1;
  b.checkpoint_bytes = 16;
  b.particle_count = 600;
  put_settled_bed(db, b);
  b.checkpoint_hash = "0123456789abcdef";
  put_settled_bed(db, b);
  EXPECT_EQ(count_rows(db, "settled_beds"), 1);
  const auto got = find_settled_bed(db, "s1");
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->checkpoint_hash, "0123456789abcdef");
  EXPECT_EQ(got->particle_count, 600);
  EXPECT_FALSE(find_settled_bed(db, "s2").has_value());
  b.particle_count = 0;
  EXPECT_THROW(put_settled_bed(db, b), InputError);
}

TEST(Simulations, CsvExportsCarryUnitsAndAnyTableExports) {
  DbTempDir dir;
  Connection db = open_database(dir.file());
  const auto [p, c] = add_powder_and_container(db);
  const std::int64_t id = insert_simulation(db, sample_record(p, c));
  std::ostringstream all, series, table;
  export_simulations_csv(db, all);
  EXPECT_NE(all.str().find("x_amplitude_m,x_frequency_hz,x_phase_rad"), std::string::npos) << all.str();
  EXPECT_NE(all.str().find("bed_height_m"), std::string::npos);
  EXPECT_NE(all.str().find(",0.00042,"), std::string::npos) << all.str();
  export_simulation_series_csv(db, id, series);
  EXPECT_EQ(series.str(), "t_s,kinetic_energy_j,packing_density_bulk_eq8\n0,1e-09,0.55\n0.05,,0.57\n0.1,,0.58\n");
  export_table_csv(db, "simulation_motion", table);
  EXPECT_EQ(table.str().substr(0, table.str().find('\n')), "simulation_id,axis,amplitude_m,frequency_hz,phase_rad");
  std::ostringstream bad;
  try {
    export_table_csv(db, "simulations; DROP TABLE powders", bad);
    ADD_FAILURE() << "accepted a bad table name";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("settled_beds"), std::string::npos) << e.what();  // lists the tables
  }
}

TEST(Simulations, VersionFourFileMigratesToTheTwinTables) {
  DbTempDir dir;
  {
    Connection db(dir.file());
    migrate(db, 4);
    EXPECT_EQ(schema_version(db), 4);
  }
  Connection db = open_database(dir.file());
  EXPECT_EQ(schema_version(db), latest_schema_version());
  const auto names = table_names(db);
  for (const char* t : {"simulation_motion", "settled_beds"})
    EXPECT_NE(std::find(names.begin(), names.end(), t), names.end()) << t;
}

}  // namespace
}  // namespace rigtwin::db
