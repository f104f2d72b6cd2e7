// `daq analyze --db --run` on a run linked to an experiment: the experiment's inverter setting
// goes through the rig's motor nameplate (Eq. 2) and its eccentric setting through the rig's
// calibration table, so the analysis reports both predictions beside the measurement.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

TEST(CliDaqAnalyzeExperiment, ComparesWithTheExperimentsMotorAndCalibration) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  std::int64_t exp_id = 0;
  {
    db::Connection conn = db::open_database(file);
    db::Rig rig;
    rig.name = "calibrated";
    for (char axis : {'x', 'y', 'z'}) {
      rig.motors.push_back({axis, 2880.0, 50.0, ""});
      // Calibration: setting 0 -> 0 mm, setting 100 -> 1 mm on every axis, at a 2 kg load.
      rig.calibration.push_back({axis, 0.0, 0.0, 2.0});
      rig.calibration.push_back({axis, 100.0, 1e-3, 2.0});
    }
    db::add_rig(conn, rig);
    db::Powder p;
    p.name = "steel";
    p.material_key = "316L";
    p.particle_density_kg_m3 = 7980.0;
    p.psd_kind = db::PsdKind::mono;
    p.psd_diameter_m = 300e-6;
    db::add_powder(conn, p);
    db::Container c;
    c.name = "c30";
    c.inner_diameter_m = 30e-3;
    c.height_m = 100e-3;
    c.diameter_tolerance_m = 0.05e-3;
    db::add_container(conn, c);
    db::ExperimentInput in;
    in.rig = "calibrated";
    in.powder = "steel";
    in.container = "c30";
    in.powder_mass_kg = 0.1;
    in.inverter_frequency_hz = {40.0, 0.0, 0.0};
    in.eccentric_setting = {50.0, 0.0, 0.0};
    in.heights_before_m.assign(10, 30e-3);
    exp_id = db::add_experiment(conn, in);
  }
  // The virtual rig at that setting: 40 Hz inverter with a 3 % extra slip, 0.52 mm (4 % above
  // the calibrated 0.5 mm at setting 50).
  const auto rec = run_cli({"daq", "record", "--db", file, "--experiment", std::to_string(exp_id), "--quiet",
                            "--source",
                            "virtual:?channels=top.x&fx=40&slip=0.03&ax_mm=0.52&noise_mm=0.001&rate_hz=4000&duration_s=2"});
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  const auto r = run_cli({"daq", "analyze", "--db", file, "--run", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& x = j.at("channels").at(0);
  ASSERT_EQ(x.at("channel"), "top.x");
  // Eq. 2: 2880 r/min at 50 Hz, 40 Hz -> 38.4 Hz nameplate; measured 0.97 x 38.4 = 37.248 Hz.
  EXPECT_NEAR(x.at("motor").at("predicted_frequency_hz").get<double>(), 38.4, 1e-9);
  EXPECT_NEAR(x.at("motor").at("implied_slip").get<double>(), 0.03, 1e-4);
  EXPECT_NEAR(x.at("eccentric").at("predicted_amplitude_mm").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(x.at("eccentric").at("relative_difference").get<double>(), 0.04, 2e-3);
}

}  // namespace
}  // namespace rigtwin::test
