// `rigtwin twin run`, `report` and `export` end to end through the real binary on a real SQLite
// file and real (small) DEM runs: the twin is stored beside its experiment with its scene, code
// version, motion, results and series; a second request reuses it and the settled bed; a lost
// checkpoint is settled again; the report is one self-contained page; CSV and VTK export work.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rigtwin/db/sensor_runs.hpp"
#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliTwin, RunStoresTheTwinBesideItsExperimentAndReusesIt) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record_virtual_run(file, 1);

  const auto first = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--json"}, small_predict_flags()));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto j = nlohmann::json::parse(first.out);
  EXPECT_FALSE(j["reused"].get<bool>());
  EXPECT_EQ(j["experiment_id"], 1);
  EXPECT_EQ(j["kind"], "twin");
  EXPECT_GE(j["particles"].get<int>(), 100);
  EXPECT_LE(j["particles"].get<int>(), 300);
  ASSERT_EQ(j["motion"].size(), 2u);  // x and z of the top table
  EXPECT_NEAR(j["motion"][0]["amplitude_mm"].get<double>(), 0.3, 0.01);
  // The virtual rig's motor at a 20 Hz inverter: 2880 / 3000 x 20 = 19.2 Hz (Eq. 2, rated slip).
  EXPECT_NEAR(j["motion"][0]["frequency_hz"].get<double>(), 19.2, 0.05);
  const double bulk = j["results"]["packing_density_bulk_eq8"].get<double>();
  EXPECT_GT(bulk, 0.45);
  EXPECT_LT(bulk, 0.70);
  EXPECT_TRUE(j["results"]["packing_density_a"].is_number());
  EXPECT_TRUE(j["results"].contains("bed_height_m"));
  EXPECT_FALSE(j["physics"]["terms"].empty());
  EXPECT_FALSE(j["limitations"].empty());
  EXPECT_NE(first.err.find("twin of experiment 1"), std::string::npos) << first.err;  // progress line
  // The prediction: the strobe series fitted and extrapolated to the experiment's 30 s.
  const auto& pr = j["prediction"];
  EXPECT_DOUBLE_EQ(pr["extrapolated_to_s"].get<double>(), 30.0);
  EXPECT_EQ(pr["replicas"], 1);
  EXPECT_GT(pr["packing_density_bulk_eq8"].get<double>(), 0.4);
  EXPECT_LT(pr["packing_density_bulk_eq8"].get<double>(), 0.75);
  EXPECT_GT(pr["packing_density_bulk_eq8_u"].get<double>(), 0.0);
  EXPECT_TRUE(pr["law"] == "inverse_log" || pr["law"] == "stretched_exponential" || pr["law"] == "exponential")
      << pr["law"];
  EXPECT_FALSE(pr["converged"].get<bool>());  // no stop rule: the cap ended it
  EXPECT_EQ(pr["particles"], j["particles"]);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_predictions WHERE experiment_id = 1"), 1);
  EXPECT_GE(count_rows(file, "SELECT count(*) FROM simulation_series WHERE name = 'strobe_packing_density_bulk_eq8'"), 7);
  const std::int64_t sim_id = j["simulation_id"].get<std::int64_t>();
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'twin' AND experiment_id = 1"), 1);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'settle'"), 1);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM settled_beds"), 1);
  EXPECT_GT(count_rows(file, "SELECT count(*) FROM simulation_series WHERE name = 'packing_density_bulk_eq8'"), 3);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE scene_text LIKE '%method = \"checkpoint\"%' "
                             "AND code_version LIKE '0.1.0+g%' AND dt_s > 0 AND wall_s > 0"),
            1);
  EXPECT_TRUE(fs::exists(dir.path / j["output_dir"].get<std::string>() / "particles_final.vtp"));

  // The same request again: reused, nothing new stored, no DEM run.
  const auto again = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--json"}, small_predict_flags()));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto k = nlohmann::json::parse(again.out);
  EXPECT_TRUE(k["reused"].get<bool>());
  EXPECT_EQ(k["simulation_id"].get<std::int64_t>(), sim_id);
  EXPECT_TRUE(k["settled_bed"]["reused"].get<bool>());
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 2);

  // The checkpoint is lost: a new run (other length) settles the bed again from its stored plan.
  fs::remove(dir.path / k["settled_bed"]["checkpoint"].get<std::string>());
  const auto resettle = run_cli({"twin", "run", "--db", file, "--experiment", "1", "--particles", "150", "--cycles", "9",
                                 "--settle-window-cycles", "0", "--replicas", "1", "--dt-s", "2e-6"});
  ASSERT_EQ(resettle.exit_code, 0) << resettle.err;
  EXPECT_NE(resettle.err.find("missing or changed; settling again"), std::string::npos) << resettle.err;
  EXPECT_TRUE(fs::exists(dir.path / k["settled_bed"]["checkpoint"].get<std::string>()));
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM settled_beds"), 1);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'twin'"), 2);

  // Report: one self-contained page with the twin in the experiment's table.
  const fs::path html = dir.path / "report.html";
  const auto rep = run_cli({"report", "--db", file, "--out", html.string()});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string page = slurp(html);
  EXPECT_GE(page.find("<svg"), 0u);
  EXPECT_NE(page.find("<div class=\"exp\" id=\"exp-1\""), std::string::npos);
  for (const char* bad : {"http:", "https:", "src=", "<link", "<script", "url(", "@import"})
    EXPECT_EQ(page.find(bad), std::string::npos) << bad;
  const auto sel = run_cli({"report", "--db", file, "--experiments", "7", "--out", html.string()});
  EXPECT_EQ(sel.exit_code, 2);
  EXPECT_NE(sel.err.find("experiment 7 not found"), std::string::npos) << sel.err;

  // Export: series CSV with units, the scene text, any table, VTK for ParaView.
  const auto ser = run_cli({"export", "series", "--db", file, "--simulation", std::to_string(sim_id)});
  ASSERT_EQ(ser.exit_code, 0) << ser.err;
  EXPECT_EQ(ser.out.rfind("t_s,", 0), 0u) << ser.out.substr(0, 80);
  EXPECT_NE(ser.out.find("packing_density_bulk_eq8"), std::string::npos);
  const auto scene = run_cli({"export", "scene", "--db", file, "--simulation", std::to_string(sim_id)});
  EXPECT_NE(scene.out.find("[[stages]]"), std::string::npos);
  const auto tab = run_cli({"export", "table", "settled_beds", "--db", file});
  EXPECT_EQ(tab.out.rfind("id,scene_hash,", 0), 0u) << tab.out;
  const auto vtk = run_cli({"export", "vtk", "--db", file, "--simulation", std::to_string(sim_id), "--out",
                            (dir.path / "vtk").string()});
  ASSERT_EQ(vtk.exit_code, 0) << vtk.err;
  EXPECT_TRUE(fs::exists(dir.path / "vtk" / "particles_final.vtp"));
  EXPECT_TRUE(fs::exists(dir.path / "vtk" / "particles.pvd"));
  const auto sims = run_cli({"export", "simulations", "--db", file});
  EXPECT_NE(sims.out.find("packing_density_bulk_eq8"), std::string::npos);
}

// Each bad input: exit 2, one line naming what is missing and how to add it, nothing stored.
TEST(CliTwin, BadInputNamesWhatIsMissingAndStoresNothing) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  auto expect_error = [&](const std::string& experiment, const std::vector<std::string>& needles) {
    const auto r = run_cli(with({"twin", "run", "--db", file, "--experiment", experiment}, small_predict_flags()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
    EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 0);
    EXPECT_EQ(count_rows(file, "SELECT count(*) FROM settled_beds"), 0);
  };
  // 1: no sensor run yet.
  expect_error("1", {"experiment 1 has no complete sensor run", "rigtwin daq record", "--experiment 1"});
  {
    db::Connection conn = db::open_database(file);
    // 2: a run of the middle table only, for an experiment on the top table.
    ASSERT_EQ(add_twin_experiment(conn, "steel300", "c30"), 2);
    // 3: a powder without a size distribution (a measured kind whose table was never entered).
    conn.exec("INSERT INTO powders (name, material_key, particle_density_kg_m3, psd_kind) "
              "VALUES ('nopsd', '316L', 7980, 'measured')");
    ASSERT_EQ(add_twin_experiment(conn, "nopsd", "c30"), 3);
    // 4: a container narrower than 20 particle radii (3 mm for 300 um).
    db::Container narrow;
    narrow.name = "c2";
    narrow.inner_diameter_m = 2e-3;
    narrow.height_m = 60e-3;
    db::add_container(conn, narrow);
    ASSERT_EQ(add_twin_experiment(conn, "steel300", "c2", 0.031 * (2.0 / 30.0) * (2.0 / 30.0)), 4);
  }
  record_virtual_run(file, 2, "middle.x,middle.z");
  expect_error("2", {"none of the carrying table 'top'", "middle.x,middle.z"});
  record_virtual_run(file, 3);
  expect_error("3", {"powder 'nopsd' has no particle size distribution", "rigtwin powder add"});
  record_virtual_run(file, 4);
  expect_error("4", {"container 'c2'", "narrower than 20 mean particle radii"});
  expect_error("9", {"experiment 9 not found"});
  const auto scene = run_cli({"twin", "run", "--db", file, "--experiment", "1", "--scene", "/nonexistent/base.toml"});
  EXPECT_EQ(scene.exit_code, 2);
  EXPECT_NE(scene.err.find("--scene"), std::string::npos) << scene.err;
  // Issue 14's bad input: no replicas, a cap shorter than the stop rule's two windows, no
  // vibration duration to extrapolate to (experiment 1 of the lab has one; a stored 0 s is none).
  auto expect_flag_error = [&](const std::vector<std::string>& args, const std::string& flag) {
    std::vector<std::string> all = {"twin", "run", "--db", file, "--experiment", "1", "--particles", "150"};
    all.insert(all.end(), args.begin(), args.end());
    const auto r = run_cli(all);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    // The error is the last line of stderr (after any progress), one line naming the flag.
    const std::string last = r.err.substr(r.err.rfind("rigtwin: error: ") == std::string::npos ? 0 : r.err.rfind("rigtwin: error: "));
    EXPECT_EQ(last.rfind("rigtwin: error: " + flag, 0), 0u) << r.err;
    EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << r.err;
    EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 0);
    EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_predictions"), 0);
  };
  record_virtual_run(file, 1);
  expect_flag_error({"--replicas", "0"}, "--replicas");
  expect_flag_error({"--cycles", "4", "--settle-window-cycles", "3"}, "--cycles");
  expect_flag_error({"--settle-window-cycles", "2.5"}, "--settle-window-cycles");
  expect_flag_error({"--duration-s", "-3"}, "--duration-s");
  expect_flag_error({"--dt-s", "fast"}, "--dt-s");  // seconds or auto
  expect_flag_error({"--dt-s", "0"}, "--dt-s");
  {
    db::Connection conn = db::open_database(file);
    conn.exec("UPDATE experiments SET vibration_duration_s = 0 WHERE id = 1");
  }
  expect_flag_error({"--cycles", "8", "--settle-window-cycles", "0"}, "--duration-s");
}


// One time origin for every reader of a sensor run (db::SensorRunData::times_s(): t = 0 at tick
// 0). A run whose first tick is not 0 (a device clock that did not start with the run): the
// phase `daq analyze --run` reports and the phase the twin stores for its motion are the same
// number, and both equal the phase the signal was generated with at t = tick x resolution.
TEST(CliTwin, ARunWhoseFirstTickIsNotZeroGivesTheSamePhaseToAnalyzeAndTwin) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  constexpr double cF = 21.5, cA = 0.3e-3, cPhiZ = 0.7, cPhiX = -0.4;
  constexpr std::int64_t cFirstTick = 7340000;  // 7.34 s of device clock before the run began
  std::int64_t run_id = 0;
  {
    db::Connection conn = db::open_database(file);
    db::SensorRunInfo info;
    info.source_uri = "test:offset-clock";
    info.experiment_id = 1;
    info.channels = {"top.x", "top.z"};
    info.tick_resolution_s = 1e-6;
    db::SensorRunWriter w(conn, info);
    run_id = w.run_id();
    for (std::int64_t i = 0; i < 3000; ++i) {  // 1.5 s at 2 kHz
      const std::int64_t tick = cFirstTick + 500 * i;
      const double t = static_cast<double>(tick) * 1e-6;
      const double v[2] = {cA * std::sin(2.0 * std::numbers::pi * cF * t + cPhiX), cA * std::sin(2.0 * std::numbers::pi * cF * t + cPhiZ)};
      w.append(tick, v);
    }
    w.finish(db::RunStatus::complete);
  }
  const auto an = run_cli({"daq", "analyze", "--db", file, "--run", std::to_string(run_id), "--json"});
  ASSERT_EQ(an.exit_code, 0) << an.err;
  const auto aj = nlohmann::json::parse(an.out);
  double analyze_phi_z = 1e9;
  for (const auto& c : aj["channels"]) {
    if (c["channel"] == "top.z") analyze_phi_z = c["phase_rad"].get<double>();
  }
  EXPECT_NEAR(std::remainder(analyze_phi_z - cPhiZ, 2.0 * std::numbers::pi), 0.0, 1e-3);
  const auto tw = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--json"}, small_predict_flags()));
  ASSERT_EQ(tw.exit_code, 0) << tw.err;
  const auto tj = nlohmann::json::parse(tw.out);
  ASSERT_EQ(tj["sensor_run_id"].get<std::int64_t>(), run_id);
  double twin_phi_z = -1e9;
  for (const auto& m : tj["motion"]) {
    if (m["axis"] == "z") twin_phi_z = m["phase_rad"].get<double>();
  }
  EXPECT_NEAR(twin_phi_z, analyze_phi_z, 1e-9);
}

}  // namespace
}  // namespace rigtwin::test
