// `rigtwin export hdf5` end to end (issue 18): a database with an experiment, a sensor run with
// NaN and a simulation (made with the test lab fixture, the real `daq record` and the db API) is
// written by the real binary, then read back here with the HDF5 C API alone (open by path,
// datasets and attributes by name: nothing of the writer's code) and compared value for value
// with what the database holds.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/simulations.hpp"
#include "run_cli.hpp"
#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

/// The reader's side: plain HDF5 C calls, each checked.
std::vector<double> read_doubles(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) return {};
  const hid_t space = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> v(static_cast<std::size_t>(n));
  EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
  H5Sclose(space);
  H5Dclose(d);
  return v;
}

std::vector<std::int64_t> read_int64s(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) return {};
  const hid_t space = H5Dget_space(d);
  std::vector<std::int64_t> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
  H5Sclose(space);
  H5Dclose(d);
  return v;
}

/// A variable-length string attribute `name` of the object at `path`.
std::string read_string_attr(hid_t file, const std::string& path, const char* name) {
  const hid_t a = H5Aopen_by_name(file, path.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << path << " @" << name;
  if (a < 0) return {};
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  char* text = nullptr;
  EXPECT_GE(H5Aread(a, type, &text), 0);
  std::string s = text != nullptr ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(a);
  return s;
}

std::string read_string_dataset(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) return {};
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  char* text = nullptr;
  EXPECT_GE(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &text), 0);
  std::string s = text != nullptr ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Dclose(d);
  return s;
}

std::vector<double> read_double_attr(hid_t file, const std::string& path, const char* name) {
  const hid_t a = H5Aopen_by_name(file, path.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << path << " @" << name;
  if (a < 0) return {};
  const hid_t space = H5Aget_space(a);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, v.data()), 0);
  H5Sclose(space);
  H5Aclose(a);
  return v;
}

/// Same value, NaN equal to NaN.
void expect_same(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i])) {
      EXPECT_TRUE(std::isnan(b[i])) << what << "[" << i << "]";
    } else {
      EXPECT_EQ(a[i], b[i]) << what << "[" << i << "]";
    }
  }
}

std::int64_t add_simulation(const std::string& file) {
  db::Connection conn = db::open_database(file);
  db::SimulationRecord r;
  r.kind = db::SimulationKind::twin;
  r.experiment_id = 1;
  r.scene_text = "[scene]\nname = \"hdf5 test\"\n";
  r.code_version = "test";
  r.seed = 42;
  r.dt_s = 1e-6;
  r.wall_s = 2.5;
  r.particle_count = 275;
  r.motion = {{'x', 0.3e-3, 20.0, 0.1}, {'z', 0.3e-3, 20.0, -0.2}};
  r.results = {{"packing_density_bulk_eq8", 0.61, ""}, {"bed_height_m", 9.8e-3, "m"}};
  r.series = {{"packing_density_bulk_eq8", {0.0, 0.05, 0.1}, {0.58, std::nan(""), 0.61}},
              {"bed_height_m", {0.0, 0.1}, {1e-2, 9.8e-3}}};
  return db::insert_simulation(conn, r);
}

TEST(CliExportHdf5, WritesExperimentsRunsAndSimulationsThatTheHdf5CApiReadsBackAsStored) {
  TempDir dir;
  const std::string dbfile = (dir.path / "lab.db").string();
  make_twin_lab(dbfile);
  // A run with dropouts (NaN) through the real recorder.
  const auto rec = run_cli({"daq", "record", "--db", dbfile, "--experiment", "1", "--quiet", "--source",
                            "virtual:?channels=top.x,top.z&rate_hz=1000&duration_s=0.5&dropout_hz=40&seed=5"});
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  const auto sim = add_simulation(dbfile);
  const auto out = dir.path / "lab.h5";
  const auto r = run_cli({"export", "hdf5", "--db", dbfile, "--out", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["experiments"], 1);
  EXPECT_EQ(j["sensor_runs"], 1);
  EXPECT_EQ(j["simulations"], 1);

  db::Connection conn(dbfile, db::OpenMode::read_only);
  const auto e = db::get_experiment(conn, 1);
  const auto run = db::load_sensor_run(conn, 1);
  const auto s = db::get_simulation(conn, sim, true);

  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  // Experiment: attributes and the Eq. 8 densities with their u.
  EXPECT_EQ(read_string_attr(f, "/experiments/1", "powder"), "steel300");
  EXPECT_EQ(read_string_attr(f, "/experiments/1", "container"), "c30");
  EXPECT_EQ(read_string_attr(f, "/experiments/1", "rig"), e.rig_name);
  EXPECT_EQ(read_double_attr(f, "/experiments/1", "mass_kg"), std::vector<double>{e.powder_mass_kg});
  EXPECT_EQ(read_double_attr(f, "/experiments/1", "duration_s"), std::vector<double>{30.0});
  EXPECT_EQ(read_double_attr(f, "/experiments/1", "inverter_frequency_hz"), (std::vector<double>{20.0, 0.0, 20.0}));
  ASSERT_EQ(e.phases.size(), 2u);
  for (const auto& p : e.phases) {
    const std::string base = "/experiments/1/";
    expect_same(read_doubles(f, base + "heights_" + p.phase + "_m"), p.heights_m, p.phase);
    EXPECT_EQ(read_string_attr(f, base + "heights_" + p.phase + "_m", "unit"), "m");
    EXPECT_EQ(read_doubles(f, base + "packing_density_" + p.phase), std::vector<double>{p.density.packing_density});
    EXPECT_EQ(read_doubles(f, base + "packing_density_u_" + p.phase),
              std::vector<double>{p.density.standard_uncertainty});
    EXPECT_EQ(read_string_attr(f, base + "packing_density_" + p.phase, "unit"), "1");
  }
  // Sensor run: ticks, the time axis, each channel in m with NaN where the sensor dropped out.
  EXPECT_EQ(read_string_attr(f, "/sensor_runs/1", "source_uri"), run.info.source_uri);
  EXPECT_EQ(read_string_attr(f, "/sensor_runs/1", "status"), "complete");
  EXPECT_EQ(read_string_attr(f, "/sensor_runs/1", "metadata"), run.info.metadata_json);
  EXPECT_EQ(read_int64s(f, "/sensor_runs/1/ticks"), run.ticks);
  expect_same(read_doubles(f, "/sensor_runs/1/time_s"), run.times_s(), "time_s");
  EXPECT_EQ(read_string_attr(f, "/sensor_runs/1/time_s", "unit"), "s");
  std::size_t nan = 0;
  for (std::size_t c = 0; c < run.info.channels.size(); ++c) {
    const std::string path = "/sensor_runs/1/" + run.info.channels[c];
    const auto v = read_doubles(f, path);
    expect_same(v, run.channel_values_m(c), path);
    for (double x : v) nan += std::isnan(x) ? 1 : 0;
    EXPECT_EQ(read_string_attr(f, path, "unit"), "m");
  }
  EXPECT_GT(nan, 0u);
  // Simulation: the scene text, motion, results and every series with units.
  const std::string sp = "/simulations/" + std::to_string(sim);
  EXPECT_EQ(read_string_dataset(f, sp + "/scene_toml"), s.scene_text);
  EXPECT_EQ(read_string_attr(f, sp, "kind"), "twin");
  EXPECT_EQ(read_doubles(f, sp + "/motion/z/phase_rad"), std::vector<double>{-0.2});
  EXPECT_EQ(read_doubles(f, sp + "/results/bed_height_m"), std::vector<double>{9.8e-3});
  EXPECT_EQ(read_string_attr(f, sp + "/results/bed_height_m", "unit"), "m");
  for (const auto& x : s.series) {
    expect_same(read_doubles(f, sp + "/series/" + x.name + "/t_s"), x.t_s, x.name);
    expect_same(read_doubles(f, sp + "/series/" + x.name + "/values"), x.values, x.name);
  }
  EXPECT_EQ(read_string_attr(f, sp + "/series/bed_height_m/values", "unit"), "m");
  EXPECT_EQ(read_string_attr(f, sp + "/series/packing_density_bulk_eq8/values", "unit"), "1");
  H5Fclose(f);

  // A selection writes only what it names.
  const auto part = dir.path / "runs.h5";
  ASSERT_EQ(run_cli({"export", "hdf5", "--db", dbfile, "--out", part.string(), "--runs", "1", "--experiments", "1",
                     "--simulations", std::to_string(sim)})
                .exit_code,
            0);
  const hid_t g = H5Fopen(part.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  EXPECT_GT(H5Lexists(g, "/sensor_runs/1", H5P_DEFAULT), 0);
  H5Fclose(g);
}

TEST(CliExportHdf5, AnExistingOutWithoutForceOrAnUnknownIdExitsTwoAndWritesNothing) {
  TempDir dir;
  const std::string dbfile = (dir.path / "lab.db").string();
  make_twin_lab(dbfile);
  const auto out = dir.path / "lab.h5";
  std::ofstream(out) << "keep me";
  auto r = run_cli({"export", "hdf5", "--db", dbfile, "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  std::ifstream in(out);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "keep me");
  const auto fresh = dir.path / "fresh.h5";
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--runs", "7"}, {"--experiments", "9"}, {"--simulations", "3"}, {"--runs", "1,x"}}) {
    r = run_cli({"export", "hdf5", "--db", dbfile, "--out", fresh.string(), flag, value});
    EXPECT_EQ(r.exit_code, 2) << flag;
    EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(fresh)) << flag;
  }
  r = run_cli({"export", "hdf5", "--db", dbfile, "--out", out.string(), "--force"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(H5Fis_hdf5(out.c_str()), 0);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path)) ++files;
  EXPECT_LE(files, 4u);  // lab.db (+ -wal, -shm), lab.h5: no temporary left
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    EXPECT_EQ(e.path().string().find(".part"), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace rigtwin::test
