// CLI tests for the model commands (`motor`, `density`, `psd`): the real binary, its exit codes,
// JSON keys and values, and one-line errors that name the flag.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

nlohmann::json parse_json(const CliResult& r) {
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\nstdout:\n" << r.out << "\nstderr:\n" << r.err;
    return {};
  }
}

// A bad-input run: exit 2, nothing on stdout, exactly one line on stderr naming `flag`.
void expect_flag_error(const std::vector<std::string>& args, const std::string& flag,
                       const std::string& fragment = "") {
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(flag), std::string::npos) << "stderr: " << r.err;
  if (!fragment.empty()) {
    EXPECT_NE(r.err.find(fragment), std::string::npos) << "stderr: " << r.err;
  }
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
}

// ---- motor (Eq. 2, Eq. 17) ----

TEST(CliMotor, WorkedExampleJson) {
  // Eq. 2: 2880 r/min at 50 Hz run at 30 Hz -> 28.8 rev/s = 1728 r/min; Eq. 17 with A = 1 mm at
  // the motor's 28.8 Hz: 1e-3 (2 pi 28.8)^2 / 9.80665 = 3.33913.
  const CliResult r = run_cli({"motor", "--rated-speed-rpm", "2880", "--rated-frequency-hz", "50",
                               "--frequency-hz", "30", "--amplitude-mm", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = parse_json(r);
  EXPECT_NEAR(j.at("speed_rev_s").get<double>(), 28.8, 1e-12);
  EXPECT_NEAR(j.at("speed_rpm").get<double>(), 1728.0, 1e-9);
  EXPECT_NEAR(j.at("excitation_frequency_hz").get<double>(), 28.8, 1e-12);
  EXPECT_NEAR(j.at("amplitude_mm").get<double>(), 1.0, 0.0);
  const double w = 2.0 * 3.14159265358979323846 * 28.8;
  EXPECT_NEAR(j.at("vibration_intensity").get<double>(), 1e-3 * w * w / 9.80665, 1e-12);
}

TEST(CliMotor, SlipAndTextOutput) {
  const CliResult r = run_cli({"motor", "--frequency-hz", "30", "--slip", "0.05"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("speed_rev_s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("27.36"), std::string::npos) << r.out;  // 28.8 * 0.95, default nameplate
}

TEST(CliMotor, FitRecoversSlip) {
  // k = 28.5 / 30 = 38 / 40 = 0.95 exactly against a nominal 0.96: slip 1 - 0.95/0.96.
  const CliResult r = run_cli({"motor", "fit", "--samples", "30:28.5,40:38", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = parse_json(r);
  EXPECT_NEAR(j.at("slip").get<double>(), 1.0 - 0.95 / 0.96, 1e-12);
  EXPECT_NEAR(j.at("effective_rated_speed_rpm").get<double>(), 2850.0, 1e-9);
  EXPECT_EQ(j.at("sample_count").get<int>(), 2);
}

TEST(CliMotor, BadInputNamesTheFlag) {
  expect_flag_error({"motor", "--frequency-hz", "abc"}, "--frequency-hz", "expected a number");
  expect_flag_error({"motor", "--frequency-hz", "30", "--rated-speed-rpm", "-2880"}, "--rated-speed-rpm");
  expect_flag_error({"motor", "--frequency-hz", "30", "--rated-frequency-hz", "0"}, "--rated-frequency-hz");
  expect_flag_error({"motor", "--frequency-hz", "30", "--slip", "1.2"}, "--slip");
  expect_flag_error({"motor"}, "--frequency-hz", "required");
  expect_flag_error({"motor", "fit", "--samples", "30:28.5,40"}, "--samples[1]");
  expect_flag_error({"motor", "fit", "--samples", "30:-1"}, "--samples[0]");
}

// ---- density (Eq. 8) ----

const std::vector<std::string> cDensityArgs{
    "density", "--mass-g", "500", "--particle-density-kg-m3", "7870", "--diameter-mm", "50",
    "--heights-mm", "40.1,39.8,40.3,40.0,39.9,40.2,40.0,39.7,40.4,39.6"};

TEST(CliDensity, HandCalculationJson) {
  // The hand calculation of tests/model/density_test.cpp: rho = 0.8089197, u = 1.897091e-3
  // (balance 0.01 g, D +- 0.05 mm by default).
  const CliResult r = run_cli(with(cDensityArgs, {"--json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = parse_json(r);
  EXPECT_NEAR(j.at("packing_density").get<double>(), 0.8089197, 1e-7);
  EXPECT_NEAR(j.at("standard_uncertainty").get<double>(), 1.897091e-3, 1e-9);
  EXPECT_NEAR(j.at("bulk_density_kg_m3").get<double>(), 6366.198, 1e-3);
  EXPECT_NEAR(j.at("mean_height_mm").get<double>(), 40.0, 1e-12);
  EXPECT_EQ(j.at("height_count").get<int>(), 10);
  for (const char* key : {"rel_u_height", "rel_u_mass", "rel_u_diameter", "expanded_uncertainty_k2"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

TEST(CliDensity, ToleranceFlagsChangeTheBudget) {
  // Zero tolerances leave only the heights' spread: u/rho = 2.041241e-3.
  const CliResult r =
      run_cli(with(cDensityArgs, {"--balance-resolution-g", "0", "--diameter-tolerance-mm", "0", "--json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = parse_json(r);
  EXPECT_NEAR(j.at("standard_uncertainty").get<double>(), 0.8089197 * 2.041241e-3, 1e-9);
}

TEST(CliDensity, MaterialFromTheCatalogue) {
  std::vector<std::string> args{"density", "--mass-g", "500", "--material", "iron", "--diameter-mm", "50",
                                "--heights-mm", "40.1,39.8,40.3,40.0,39.9,40.2,40.0,39.7,40.4,39.6", "--json"};
  const CliResult r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(parse_json(r).at("particle_density_kg_m3").get<double>(), 7870.0, 0.0);
  args[4] = "mithril";
  expect_flag_error(args, "--material", "316L");
}

TEST(CliDensity, BadInputNamesTheFlag) {
  auto args = cDensityArgs;
  args[2] = "-5";
  expect_flag_error(args, "--mass-g", "> 0");
  args = cDensityArgs;
  args[2] = "five";
  expect_flag_error(args, "--mass-g", "expected a number");
  args = cDensityArgs;
  args[8] = "40.1,39.8,40.3,0,39.9,40.2,40.0,39.7,40.4,39.6";
  expect_flag_error(args, "--heights-mm[3]");
  args[8] = "40.1,39.8,40.3,-1,39.9,40.2,40.0,39.7,40.4,39.6";
  expect_flag_error(args, "--heights-mm[3]");
  args[8] = "40.1,39.8,40.3,40,39.9,40.2,40.0";
  expect_flag_error(args, "--heights-mm", "expected at least 10 readings, got 7");
  args[8] = "40.1,39.8,x,40";
  expect_flag_error(args, "--heights-mm[2]", "expected a number");
  args[8] = "40.1,39.8,nan,40";
  expect_flag_error(args, "--heights-mm[2]");
  expect_flag_error(with(cDensityArgs, {"--required-heights", "12"}), "--heights-mm",
                    "expected at least 12 readings, got 10");
  args = cDensityArgs;
  args[6] = "0";
  expect_flag_error(args, "--diameter-mm");
  expect_flag_error(with(cDensityArgs, {"--balance-resolution-g", "-0.01"}), "--balance-resolution-g");
  expect_flag_error({"density", "--mass-g", "500", "--diameter-mm", "50", "--heights-mm", "1,2"},
                    "--particle-density-kg-m3", "required");
}

TEST(CliDensity, FewerHeightsAcceptedWhenTheProtocolSaysSo) {
  const CliResult r = run_cli({"density", "--mass-g", "500", "--particle-density-kg-m3", "7870", "--diameter-mm",
                               "50", "--heights-mm", "40.1,39.9,40.0", "--required-heights", "3", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(parse_json(r).at("height_count").get<int>(), 3);
}

// ---- psd (Eq. 3-7) ----

std::vector<double> parse_csv(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "diameter_um");
  std::vector<double> v;
  while (std::getline(in, line)) v.push_back(std::stod(line));
  return v;
}

TEST(CliPsd, SampleWritesReproducibleCsvWithinTheCut) {
  const std::vector<std::string> args{"psd", "sample", "--distribution", "gaussian", "--mean-um", "30",
                                      "--std-um", "6", "--count", "2000", "--seed", "17"};
  const CliResult a = run_cli(args);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto d = parse_csv(a.out);
  ASSERT_EQ(d.size(), 2000U);
  for (double x : d) {
    EXPECT_GE(x, 12.0);  // mean - 3 sigma
    EXPECT_LE(x, 48.0);
  }
  EXPECT_EQ(run_cli(args).out, a.out);  // same seed, same text
  auto other = args;
  other.back() = "18";
  EXPECT_NE(run_cli(other).out, a.out);
}

TEST(CliPsd, SampleStatsMatchAnalyticStats) {
  // Log-normal d_g = 30 um, sigma_g = 1.2: sample mean of 100 000 draws against the analytic
  // truncated mean within 5 standard errors (sigma / sqrt(N)).
  const std::vector<std::string> dist{"--distribution", "lognormal", "--mean-um", "30", "--geometric-std", "1.2"};
  auto sample_args = with({"psd", "sample"}, dist);
  sample_args = with(sample_args, {"--count", "100000", "--seed", "5", "--stats", "--json"});
  const CliResult s = run_cli(sample_args);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const CliResult a = run_cli(with(with({"psd", "stats"}, dist), {"--json"}));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto js = parse_json(s);
  const auto ja = parse_json(a);
  EXPECT_EQ(js.at("count").get<int>(), 100000);
  EXPECT_EQ(ja.at("source").get<std::string>(), "analytic");
  EXPECT_NEAR(ja.at("d50_um").get<double>(), 30.0, 1e-10);  // log-normal median = d_g
  const double se = ja.at("std_um").get<double>() / std::sqrt(100000.0);
  EXPECT_NEAR(js.at("mean_um").get<double>(), ja.at("mean_um").get<double>(), 5.0 * se);
  EXPECT_NEAR(js.at("geometric_std").get<double>(), 1.2, 0.01);
  for (const char* key : {"std_um", "skewness", "d10_um", "d90_um", "min_um", "max_um"}) {
    EXPECT_TRUE(js.contains(key)) << key;
  }
}

TEST(CliPsd, MonoAndMeasured) {
  const CliResult m = run_cli({"psd", "sample", "--distribution", "mono", "--mean-um", "30", "--count", "3",
                               "--seed", "1"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto d = parse_csv(m.out);
  ASSERT_EQ(d.size(), 3U);
  for (double x : d) EXPECT_NEAR(x, 30.0, 1e-12);
  const CliResult t = run_cli({"psd", "stats", "--distribution", "measured", "--sizes-um", "10,20",
                               "--cumulative-percent", "0,100", "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto j = parse_json(t);
  EXPECT_NEAR(j.at("mean_um").get<double>(), 15.0, 1e-12);  // uniform on [10, 20]
  EXPECT_NEAR(j.at("d10_um").get<double>(), 11.0, 1e-12);
}

TEST(CliPsd, BadInputNamesTheFlag) {
  const std::vector<std::string> base{"psd", "sample", "--distribution", "gaussian", "--mean-um", "30"};
  expect_flag_error(with(base, {"--std-um", "-6", "--count", "5", "--seed", "1"}), "--std-um");
  expect_flag_error(with(base, {"--count", "5", "--seed", "1"}), "--std-um", "required");
  expect_flag_error(with(base, {"--std-um", "6", "--count", "2.5", "--seed", "1"}), "--count");
  expect_flag_error(with(base, {"--std-um", "6", "--count", "5", "--seed", "-1"}), "--seed");
  expect_flag_error(with(base, {"--std-um", "6", "--count", "5", "--seed", "1", "--min-um", "40", "--max-um", "30"}),
                    "--max-um");
  expect_flag_error({"psd", "stats", "--distribution", "lognormal", "--mean-um", "30", "--geometric-std", "0.9"},
                    "--geometric-std", "> 1");
  expect_flag_error({"psd", "stats", "--distribution", "measured", "--sizes-um", "10,20,30,40",
                     "--cumulative-percent", "0,40,35,100"},
                    "--cumulative-percent[2]", "must not decrease");
  expect_flag_error({"psd", "stats", "--distribution", "measured", "--sizes-um", "10,30,20",
                     "--cumulative-percent", "0,50,100"},
                    "--sizes-um[2]");
  const CliResult r = run_cli({"psd", "stats", "--distribution", "weibull", "--mean-um", "30"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--distribution"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rigtwin::test
