// `rigtwin twin run --drive sine|series` through the real binary (docs/twin.md "The measured
// motion"): the series drive runs on a virtual-rig log with a 2nd harmonic and says so in its
// JSON and stored results; a bad --drive value and a log with long dropouts are refused naming
// --drive (and the channel) before anything runs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

void record(const std::string& file, const std::string& extra) {
  const auto r = run_cli({"daq", "record", "--db", file, "--experiment", "1", "--quiet", "--source",
                          "virtual:?channels=top.x,top.z&fx=20&fz=20&ax_mm=0&az_mm=0.3&noise_mm=0.001&rate_hz=2000"
                          "&duration_s=1.5&seed=3" + extra});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliDrive, SeriesDriveRunsOnAHarmonicLogAndSaysSo) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record(file, "&h2=0.2&h2_phase_rad=0.5");
  const auto r = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--drive", "series", "--json"},
                              small_predict_flags()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["drive"], "series");
  EXPECT_EQ(j["prediction"]["drive"], "series");
  EXPECT_EQ(j["results"]["drive_series"], 1.0);
  EXPECT_EQ(j["results"]["drive_lowpass_harmonics"], 5.0);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulation_results WHERE key = 'drive_series' AND value = 1"), 1);
  const auto text = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--drive", "series"},
                                 small_predict_flags()));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("(series drive"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("reused"), std::string::npos) << text.out;
}

TEST(CliDrive, BadDriveAndLongDropoutsAreRefusedNamingTheFlag) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  // 30 ms dropouts (0.58 periods at 19.2 Hz) at about 4 per second and channel.
  record(file, "&dropout_hz=8&dropout_ms=30");
  const auto bad = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--drive", "measured"},
                                small_predict_flags()));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--drive: expected sine"), std::string::npos) << bad.err;
  const auto gap = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--drive", "series"},
                                small_predict_flags()));
  EXPECT_EQ(gap.exit_code, 2);
  EXPECT_NE(gap.err.find("--drive: channel top.z: no sample for"), std::string::npos) << gap.err;
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'twin'"), 0);
}

}  // namespace
}  // namespace rigtwin::test
