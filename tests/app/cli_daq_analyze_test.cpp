// `rigtwin daq analyze` end to end: the real binary on a CSV log written here and on a sensor
// run stored in a real SQLite file, against the known parameters of the synthetic signal.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "run_cli.hpp"

namespace {

using rigtwin::test::run_cli;
using rigtwin::test::TempDir;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFs = 2000.0;

// top.x: 0.5 mm at 38.016 Hz (Eq. 2 at 40 Hz, 2880 r/min nameplate, 1 % extra slip), offset
// 0.1 mm, 1 s start-up and run-down ramps (amplitude and frequency from 30 %) around a 4 s
// plateau; its plateau phase follows from the integrated ramp (plateau_phase_x).
// top.z: 0.2 mm, 38.016 Hz, phase -1.0, no ramps. A deterministic +-1 um dither stands in for sensor noise.
constexpr double kF = 38.4 * 0.99;

double ramp(double t) { return std::min({1.0, t / 1.0, (6.0 - t) / 1.0}); }

struct Rows {
  std::vector<double> t, x, z;
};

Rows make_rows() {
  Rows r;
  double theta = 0.0;  // integrated phase of the ramped channel, equal to 2 pi f t + 0.4 on the plateau
  for (int i = 0; i < static_cast<int>(6.0 * kFs); ++i) {
    const double t = i / kFs;
    const double s = 0.3 + 0.7 * ramp(t);
    r.t.push_back(t);
    r.x.push_back(0.5e-3 * s * std::sin(theta) + 0.1e-3 + 1e-6 * std::sin(1234.5 * i));
    r.z.push_back(0.2e-3 * std::sin(2 * kPi * kF * t - 1.0) + 1e-6 * std::cos(987.6 * i));
    theta += 2 * kPi * kF * s / kFs;
  }
  return r;
}

/// The plateau phase of top.x at t = 0: theta(t) - 2 pi f t on the plateau.
double plateau_phase_x() {
  double theta = 0.0;
  for (int i = 0; i < static_cast<int>(3.0 * kFs); ++i) theta += 2 * kPi * kF * (0.3 + 0.7 * ramp(i / kFs)) / kFs;
  return std::remainder(theta - 2 * kPi * kF * 3.0, 2 * kPi);
}

std::string write_log(const TempDir& dir) {
  const Rows r = make_rows();
  const auto path = (dir.path / "run.csv").string();
  std::ofstream f(path);
  f << "# rig: test\n# sample_rate_hz: 2000\ntime_s,top.x_mm,top.z_mm\n";
  char line[128];
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (i == 3000) {
      f << "garbled,line\n";  // a bad line is skipped and counted
    }
    if (i % 500 == 7) {
      std::snprintf(line, sizeof line, "%.6f,,%.9f\n", r.t[i], r.z[i] * 1e3);  // missing top.x
    } else {
      std::snprintf(line, sizeof line, "%.6f,%.9f,%.9f\n", r.t[i], r.x[i] * 1e3, r.z[i] * 1e3);
    }
    f << line;
  }
  return path;
}

const nlohmann::json& channel(const nlohmann::json& j, const std::string& name) {
  for (const auto& c : j.at("channels")) {
    if (c.at("channel") == name) return c;
  }
  throw std::runtime_error("channel " + name + " missing in output");
}

TEST(CliDaqAnalyze, LogRecoversKnownParametersInTheSteadyWindow) {
  TempDir dir;
  const auto log = write_log(dir);
  const auto r = run_cli({"daq", "analyze", "--log", log, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("bad_lines"), 1);
  const auto& x = channel(j, "top.x");
  EXPECT_NEAR(x.at("amplitude_mm").get<double>(), 0.5, 0.005);
  EXPECT_NEAR(x.at("frequency_hz").get<double>(), kF, 1e-3);
  EXPECT_NEAR(std::remainder(x.at("phase_rad").get<double>() - plateau_phase_x(), 2 * kPi), 0.0, 0.01);
  EXPECT_NEAR(x.at("offset_mm").get<double>(), 0.1, 0.002);
  EXPECT_GT(x.at("amplitude_u_mm").get<double>(), 0.0);
  EXPECT_GT(x.at("frequency_u_hz").get<double>(), 0.0);
  EXPECT_LT(x.at("residual_rms_mm").get<double>(), 0.01);
  EXPECT_GT(x.at("samples_missing").get<int>(), 0);
  EXPECT_TRUE(x.at("steady_window").at("found").get<bool>());
  EXPECT_NEAR(x.at("steady_window").at("start_s").get<double>(), 1.0, 0.25);
  EXPECT_NEAR(x.at("steady_window").at("end_s").get<double>(), 5.0, 0.25);
  const auto& z = channel(j, "top.z");
  EXPECT_NEAR(z.at("amplitude_mm").get<double>(), 0.2, 1e-4);
  EXPECT_NEAR(z.at("phase_rad").get<double>(), -1.0, 1e-3);
  EXPECT_EQ(z.at("method"), "four-parameter gauss-newton");
}

TEST(CliDaqAnalyze, TextTableAndTrackingAndMotorComparison) {
  TempDir dir;
  const auto log = write_log(dir);
  const auto r = run_cli({"daq", "analyze", "--log", log, "--channels", "top.z", "--window-s", "1",
                          "--inverter-hz", "40", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("channels").size(), 1u);
  const auto& z = channel(j, "top.z");
  ASSERT_EQ(z.at("track").size(), 6u);
  for (const auto& w : z.at("track")) {
    ASSERT_TRUE(w.at("ok").get<bool>());
    EXPECT_NEAR(w.at("frequency_hz").get<double>(), kF, 1e-3);
  }
  EXPECT_NEAR(z.at("motor").at("predicted_frequency_hz").get<double>(), 38.4, 1e-9);  // Eq. 2
  EXPECT_NEAR(z.at("motor").at("implied_slip").get<double>(), 0.01, 1e-4);

  const auto text = run_cli({"daq", "analyze", "--log", log});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("top.x"), std::string::npos);
  EXPECT_NE(text.out.find("amplitude_mm"), std::string::npos);
  EXPECT_NE(text.out.find("0.2000"), std::string::npos);  // top.z amplitude
}

TEST(CliDaqAnalyze, KnownFrequencyUsesTheThreeParameterFit) {
  TempDir dir;
  const auto log = write_log(dir);
  const auto r = run_cli({"daq", "analyze", "--log", log, "--channels", "top.z", "--known-frequency-hz",
                          std::to_string(kF), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // keep the document alive: channel() returns into it
  const auto& z = channel(j, "top.z");
  EXPECT_EQ(z.at("method"), "three-parameter");
  EXPECT_NEAR(z.at("phase_rad").get<double>(), -1.0, 1e-3);
  EXPECT_EQ(z.at("frequency_u_hz").get<double>(), 0.0);
}

TEST(CliDaqAnalyze, MissingChannelNamesItAndTheChannelsThatExist) {
  TempDir dir;
  const auto log = write_log(dir);
  const auto absent = run_cli({"daq", "analyze", "--log", log, "--channels", "top.x,middle.y"});
  EXPECT_EQ(absent.exit_code, 2);
  EXPECT_NE(absent.err.find("middle.y"), std::string::npos) << absent.err;
  EXPECT_NE(absent.err.find("top.x, top.z"), std::string::npos) << absent.err;
  EXPECT_TRUE(absent.out.empty());
  const auto unknown = run_cli({"daq", "analyze", "--log", log, "--channels", "top.q"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown channel 'top.q'"), std::string::npos) << unknown.err;
}

TEST(CliDaqAnalyze, BadArgumentsExitTwo) {
  TempDir dir;
  const auto log = write_log(dir);
  EXPECT_EQ(run_cli({"daq", "analyze"}).exit_code, 2);
  EXPECT_EQ(run_cli({"daq", "analyze", "--log", (dir.path / "nope.csv").string()}).exit_code, 2);
  const auto w = run_cli({"daq", "analyze", "--log", log, "--window-s", "-1"});
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("--window-s"), std::string::npos);
  EXPECT_EQ(run_cli({"daq", "analyze", "--log", log, "--inverter-hz", "40,45"}).exit_code, 2);
}

TEST(CliDaqAnalyze, SensorRunFromTheDatabase) {
  TempDir dir;
  const auto db_file = (dir.path / "rig.db").string();
  const Rows rows = make_rows();
  std::int64_t run_id = 0;
  {
    rigtwin::db::Connection db(db_file);
    rigtwin::db::migrate(db);
    rigtwin::db::SensorRunInfo info;
    info.source_uri = "test:";
    info.channels = {"top.x", "top.z"};
    info.tick_resolution_s = 1e-6;
    rigtwin::db::SensorRunWriter w(db, info);
    run_id = w.run_id();
    for (std::size_t i = 0; i < rows.t.size(); ++i) {
      const double v[2] = {rows.x[i], rows.z[i]};
      w.append(static_cast<std::int64_t>(i) * 500, v);  // 500 us per sample
    }
    w.finish(rigtwin::db::RunStatus::complete);
  }
  const auto r = run_cli({"daq", "analyze", "--db", db_file, "--run", std::to_string(run_id), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(channel(j, "top.x").at("amplitude_mm").get<double>(), 0.5, 0.005);
  EXPECT_NEAR(channel(j, "top.z").at("phase_rad").get<double>(), -1.0, 1e-3);
  const auto missing = run_cli({"daq", "analyze", "--db", db_file, "--run", "99"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("99"), std::string::npos);
}


TEST(CliDaqAnalyze, AnAccelerometerGivesTheDisplacementOfTheSameMotionAndTheAirIsSummarised) {
  // Issue 18: an accelerometer beside each displacement sensor of the same (virtual) table; its
  // fit, divided by (2 pi f)^2 (daq/acceleration.hpp), must agree with the displacement sensor's
  // within their combined u, and both with the rig's truth.
  TempDir dir;
  const auto db_file = (dir.path / "rig.db").string();
  const auto rec = run_cli({"daq", "record", "--source",
                            "virtual:?table=top&accel=1&env=1&f=25&a_mm=0.3&az_mm=0.2&pz_rad=0.7&rate_hz=4000&"
                            "duration_s=2&noise_mm=0.002&accel_noise_m_s2=0.05&seed=5",
                            "--db", db_file, "--json"});
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  const auto run = std::to_string(nlohmann::json::parse(rec.out)["run_id"].get<int>());
  const auto r = run_cli({"daq", "analyze", "--db", db_file, "--run", run, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const std::string axis : {"x", "z"}) {
    const auto& d = channel(j, "top." + axis);
    const auto& a = channel(j, "top." + axis + ".accel");
    EXPECT_EQ(a.at("quantity"), "acceleration");
    EXPECT_EQ(a.at("from_acceleration"), true);
    const double truth = axis == "x" ? 0.3 : 0.2;
    const double ua = a.at("amplitude_u_mm").get<double>(), ud = d.at("amplitude_u_mm").get<double>();
    EXPECT_GT(ua, 0.0);
    EXPECT_NEAR(a.at("amplitude_mm").get<double>(), d.at("amplitude_mm").get<double>(), 4.0 * std::hypot(ua, ud))
        << axis;
    EXPECT_NEAR(a.at("amplitude_mm").get<double>(), truth, 4.0 * ua) << axis;
    EXPECT_NEAR(a.at("frequency_hz").get<double>(), d.at("frequency_hz").get<double>(),
                4.0 * std::hypot(a.at("frequency_u_hz").get<double>(), d.at("frequency_u_hz").get<double>()));
    const double dphi = std::remainder(a.at("phase_rad").get<double>() - d.at("phase_rad").get<double>(), 2 * M_PI);
    EXPECT_NEAR(dphi, 0.0, 4.0 * std::hypot(a.at("phase_u_rad").get<double>(), d.at("phase_u_rad").get<double>()))
        << axis;
    // The accelerometer's own amplitude is A (2 pi f)^2.
    const double w = 2 * M_PI * a.at("frequency_hz").get<double>();
    EXPECT_NEAR(a.at("acceleration").at("amplitude_m_s2").get<double>(), truth * 1e-3 * w * w, 0.01 * truth * 1e-3 * w * w);
  }
  const auto& t = channel(j, "top.temperature");
  EXPECT_EQ(t.at("quantity"), "temperature");
  EXPECT_NEAR(t.at("mean_c").get<double>(), 22.0, 0.05);
  EXPECT_NEAR(channel(j, "top.humidity").at("mean_percent").get<double>(), 45.0, 0.5);
  // The text table says where the amplitude came from.
  const auto text = run_cli({"daq", "analyze", "--db", db_file, "--run", run});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("from acceleration"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("% RH"), std::string::npos) << text.out;
}

}  // namespace
