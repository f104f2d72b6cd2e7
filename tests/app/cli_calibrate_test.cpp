// `rigtwin calibrate` and `rigtwin optimize` through the real binary on the small twin lab
// (twin_fixture.hpp): a one-parameter calibration on a small bed (issue 15: "a calibration with
// one parameter on a small bed runs in the default suite") is stored as the powder's active
// calibration, run again it reruns nothing, and `twin run` then uses it (and not with
// --calibration none); a small optimisation stores its runs and reruns none; bad inputs are one
// line naming the flag, exit 2, with nothing stored. The algorithms' own tests (coverage of the
// truth, analytic surfaces) are tests/twin/calibration_test.cpp and bayes_opt_test.cpp.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/twin/calibrated_surrogate.hpp"
#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

std::vector<std::string> calibrate_args(const std::string& file) {
  return with({"calibrate", "--db", file, "--experiments", "1", "--params", "friction", "--budget", "5", "--jobs",
               "2", "--json"},
              small_predict_flags());
}

std::vector<std::string> optimize_flags() { return small_predict_flags(); }  // one replica per point

TEST(CliCalibrate, OneParameterOnASmallBedIsStoredActiveAndUsedByTwinRun) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record_virtual_run(file, 1);
  const auto r = run_cli(calibrate_args(file));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& f = j["parameters"]["friction"];
  const double mean = f["mean"].get<double>();
  const auto ci95 = f["ci95"].get<std::vector<double>>();
  const auto ci68 = f["ci68"].get<std::vector<double>>();
  // Inside the default prior 0.05..0.8 and ordered; the 68 % interval inside the 95 % one.
  EXPECT_GE(ci95[0], 0.05 - 1e-12);
  EXPECT_LE(ci95[1], 0.8 + 1e-12);
  EXPECT_LT(ci95[0], ci95[1]);
  EXPECT_LE(ci95[0], ci68[0]);
  EXPECT_GE(ci95[1], ci68[1]);
  EXPECT_GT(mean, ci95[0]);
  EXPECT_LT(mean, ci95[1]);
  EXPECT_EQ(j["runs"], 5);  // 4 initial (2 d + 2) + 1 sequential, x 1 experiment
  ASSERT_EQ(j["experiments"].size(), 1U);
  // The measured side is the experiment's Eq. 8 after vibration.
  double measured_after = 0.0;
  {
    db::Connection c(file, db::OpenMode::read_only);
    db::Statement st =
        c.prepare("SELECT packing_density FROM experiment_densities WHERE experiment_id = 1 AND phase = 'after'");
    ASSERT_TRUE(st.step());
    measured_after = st.column_double(0);
  }
  EXPECT_NEAR(j["experiments"][0]["measured"].get<double>(), measured_after, 1e-12);
  EXPECT_TRUE(j["active"].get<bool>());
  EXPECT_GE(j["surrogate_check"]["runs"].get<int>(), 5);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibrations WHERE active = 1"), 1);
  // Every design point's prediction is stored and linked, but for those no law fitted (their
  // last reading stood in, "fallback").
  ASSERT_EQ(j["design"].size(), 5U);
  int fitted = 0;
  for (const auto& d : j["design"]) fitted += d["predictions"][0]["fallback"].get<bool>() ? 0 : 1;
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibration_predictions"), fitted);
  // Five design points, five beds of their own friction, five vibrations.
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'settle'"), 5);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'twin'"), 5);

  // Run again: the same design meets every stored run; nothing is run twice.
  const auto again = run_cli(calibrate_args(file));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 10);
  const auto j2 = nlohmann::json::parse(again.out);
  EXPECT_DOUBLE_EQ(j2["parameters"]["friction"]["mean"].get<double>(), mean);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibrations WHERE active = 1"), 1);

  // `twin run` uses the active calibration and says so; --calibration none does not.
  const auto tw = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--json"}, small_predict_flags()));
  ASSERT_EQ(tw.exit_code, 0) << tw.err;
  EXPECT_NE(tw.err.find("contact parameters from calibration 2"), std::string::npos) << tw.err;
  EXPECT_EQ(nlohmann::json::parse(tw.out)["calibration_id"], 2);
  const auto plain = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--calibration", "none", "--json"},
                                  small_predict_flags()));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.err.find("contact parameters from"), std::string::npos) << plain.err;
  EXPECT_TRUE(nlohmann::json::parse(plain.out)["calibration_id"].is_null());

  const auto list = run_cli({"calibrate", "list", "--db", file, "--json"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(nlohmann::json::parse(list.out).size(), 2U);
  const auto act = run_cli({"calibrate", "activate", "1", "--db", file});
  EXPECT_EQ(act.exit_code, 0) << act.err;
  EXPECT_EQ(count_rows(file, "SELECT id FROM twin_calibrations WHERE active = 1"), 1);
  const auto show = run_cli({"calibrate", "show", "1", "--db", file});
  EXPECT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("friction"), std::string::npos) << show.out;

  // The live twin's model from this stored calibration (issue 17, twin/calibrated_surrogate.hpp):
  // refitted from the record it gives calibrate's own fit back at the experiment; the same record
  // without the keys stored since (each experiment's condition, the seed, each run's u_random),
  // as every calibration made before, yields the same surrogate: the condition comes back from
  // the sensor run and u_random from the stored predictions.
  {
    db::Connection c(file, db::OpenMode::read_only);
    const db::CalibrationRecord rec = db::get_calibration(c, 1);
    const twin::CalibrationDesign design = twin::calibration_design(c, rec);
    ASSERT_EQ(design.targets.size(), 1U);
    ASSERT_EQ(design.thetas.size(), 5U);
    const twin::CalibratedSurrogate sur(design);
    const auto at = sur.at_targets();
    EXPECT_NEAR(at[0].value, rec.experiments[0].calibrated, 1e-3 + at[0].u_parameters);
    EXPECT_FALSE(at[0].extrapolated) << at[0].note;
    nlohmann::json legacy = nlohmann::json::parse(rec.summary_json);
    for (const char* key : {"targets", "design_seed", "condition_names"}) legacy.erase(key);
    for (auto& d : legacy["design"]) {
      for (auto& p : d["predictions"]) p.erase("u_random");
    }
    db::CalibrationRecord old = rec;
    old.summary_json = legacy.dump();
    const twin::CalibrationDesign od = twin::calibration_design(c, old);
    EXPECT_NEAR(od.targets[0].condition[0], design.targets[0].condition[0], 1e-12);
    EXPECT_NEAR(od.targets[0].condition[1], design.targets[0].condition[1], 1e-12);
    for (std::size_t i = 0; i < od.predictions.size(); ++i) {
      EXPECT_NEAR(od.predictions[i][0].u_random, design.predictions[i][0].u_random, 1e-15) << i;
    }
    EXPECT_NEAR(twin::CalibratedSurrogate(od).at_targets()[0].value, at[0].value, 1e-12);
  }

  // The report: prior against posterior of both calibrations.
  const std::string page = (dir.path / "r.html").string();
  const auto rep = run_cli({"report", "--db", file, "--out", page});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Calibration 1 of steel300 (active)"), std::string::npos);
  EXPECT_NE(html.find("Calibration 2 of steel300:"), std::string::npos);
}

TEST(CliCalibrate, AKilledCalibrationResumesWithoutRerunningItsStoredRuns) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record_virtual_run(file, 1);
  const std::string twin_runs = "SELECT count(*) FROM simulations WHERE kind = 'twin'";
  const std::int64_t stored = kill_once_stored(spawn_rigtwin(calibrate_args(file)), file, twin_runs);
  ASSERT_GE(stored, 1) << "no run finished in time";
  const std::int64_t after_kill = count_rows(file, twin_runs);
  ASSERT_LT(after_kill, 5) << "finished before it could be killed";
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibrations"), 0);  // nothing half-stored

  const auto resumed = run_cli(calibrate_args(file));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  // Every design point run once: the runs stored before the kill were met again, not rerun.
  EXPECT_EQ(count_rows(file, twin_runs), 5);
  EXPECT_EQ(count_rows(file, "SELECT count(DISTINCT content_hash) FROM simulations WHERE kind = 'twin'"), 5);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'settle'"), 5);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibrations"), 1);
}

TEST(CliCalibrate, BadInputIsOneLineNamingTheFlagAndStoresNothing) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record_virtual_run(file, 1);
  auto expect_refused = [&](const std::vector<std::string>& extra, const std::string& flag, const std::string& text) {
    const auto r = run_cli(with({"calibrate", "--db", file}, extra));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  expect_refused({"--experiments", "1", "--params", "friction,restitution", "--budget", "40"}, "--experiments",
                 "at least 2 experiments");
  expect_refused({"--experiments", "1", "--params", "friction", "--prior", "friction=-0.1:0.5", "--budget", "40"},
                 "--prior", "physical range");
  expect_refused({"--experiments", "1", "--params", "restitution", "--prior", "restitution=0.5:1.2", "--budget", "40"},
                 "--prior", "physical range");
  expect_refused({"--experiments", "1", "--params", "friction", "--budget", "2"}, "--budget", "needs 4 runs");
  expect_refused({"--experiments", "1", "--params", "stickiness", "--budget", "20"}, "--params", "unknown parameter");
  expect_refused({"--experiments", "9", "--params", "friction", "--budget", "20"}, "--experiments", "not found");
  expect_refused({"--params", "friction", "--budget", "20"}, "--experiments", "--powder");
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 0);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM twin_calibrations"), 0);
}

TEST(CliOptimize, ASmallBoxIsSearchedStoredAndResumedWithoutReruns) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  const std::vector<std::string> args = with({"optimize", "--db", file, "--powder", "steel300", "--container", "c30",
                                              "--amplitudes-mm", "0.1:0.4", "--frequencies-hz", "15:40", "--axes",
                                              "z", "--budget", "4", "--initial", "3", "--jobs", "2", "--json"},
                                             optimize_flags());
  const auto r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["runs"].size(), 4U);
  const auto& o = j["optimum"];
  EXPECT_GE(o["amplitude_mm"].get<double>(), 0.1);
  EXPECT_LE(o["amplitude_mm"].get<double>(), 0.4);
  EXPECT_GE(o["frequency_hz"].get<double>(), 15.0);
  EXPECT_LE(o["frequency_hz"].get<double>(), 40.0);
  EXPECT_GT(o["packing_density"].get<double>(), 0.3);
  EXPECT_LT(o["packing_density"].get<double>(), 0.75);
  EXPECT_GE(o["packing_density_u"].get<double>(), 0.0);
  const double p = j["probability_better_elsewhere"].get<double>();
  EXPECT_GE(p, 0.0);
  EXPECT_LE(p, 1.0);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'sweep'"), 4);
  for (const auto& run : j["runs"]) EXPECT_FALSE(run["reused"].get<bool>()) << run.dump();

  const auto again = run_cli(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto j_again = nlohmann::json::parse(again.out);  // kept: a range-for over a temporary's member dangles
  for (const auto& run : j_again["runs"]) EXPECT_TRUE(run["reused"].get<bool>()) << run.dump();
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'sweep'"), 4);

  // The report maps the twin's predicted density over the box, from the stored optimisation.
  const std::string page = (dir.path / "r.html").string();
  const auto rep = run_cli({"report", "--db", file, "--out", page});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("optimize steel300 in c30: the twin&#39;s predicted packing density"), std::string::npos);
  EXPECT_NE(html.find("optimum: A "), std::string::npos);
}

TEST(CliOptimize, ABoxBeyondTheRigOrTheBudgetIsRefused) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  auto refused = [&](const std::vector<std::string>& extra, const std::string& flag, const std::string& text) {
    const auto r = run_cli(with({"optimize", "--db", file, "--powder", "steel300", "--container", "c30"}, extra));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
  };
  // yang2020's motors: 2880 r/min at 50 Hz, so 48 Hz at most (db/experiments.hpp).
  refused({"--amplitudes-mm", "0.1:0.4", "--frequencies-hz", "5:60", "--budget", "17"}, "--frequencies-hz", "48 Hz");
  refused({"--amplitudes-mm", "0.1:0.4", "--frequencies-hz", "35", "--budget", "17"}, "--frequencies-hz", "LO:HI");
  refused({"--amplitudes-mm", "0.4:0.1", "--frequencies-hz", "5:35", "--budget", "17"}, "--amplitudes-mm", "LO < HI");
  refused({"--amplitudes-mm", "0.1:0.4", "--frequencies-hz", "5:35", "--budget", "2"}, "--budget", "initial design");
  // A rig whose eccentric calibration spans 0.1-0.3 mm on z: 0.4 mm is beyond it.
  {
    db::Connection conn = db::open_database(file);
    db::Rig rig;
    rig.name = "calibrated";
    rig.motors = {{'z', 2880.0, 50.0, ""}};
    rig.calibration = {{'z', 20.0, 0.1e-3, 1.0}, {'z', 60.0, 0.3e-3, 1.0}};
    db::add_rig(conn, rig);
  }
  refused({"--rig", "calibrated", "--axes", "z", "--amplitudes-mm", "0.1:0.4", "--frequencies-hz", "5:35", "--budget",
           "17"},
          "--amplitudes-mm", "eccentric calibration");
  refused({"--rig", "nope", "--amplitudes-mm", "0.1:0.3", "--frequencies-hz", "5:35", "--budget", "17"}, "--rig",
          "not found");
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 0);
}

}  // namespace
}  // namespace rigtwin::test
