// `rigtwin sweep`: every grid point a stored simulation, run two at a time; a sweep killed
// (SIGKILL) after its first point and started again runs only the missing points, so nothing is
// stored twice; a third start runs nothing.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

TEST(CliSweep, KilledSweepResumesWithoutDuplicates) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  const std::vector<std::string> args = small_grid_sweep_args(file);
  const std::string& count_sql = cGridSweepCountSql;
  const std::int64_t stored = kill_once_stored(spawn_rigtwin(args), file, count_sql);
  ASSERT_GE(stored, 1) << "no point finished in time";
  const std::int64_t after_kill = count_rows(file, count_sql);
  ASSERT_LT(after_kill, 4) << "finished before it could be killed; the test needs a slower grid";

  std::vector<std::string> json_args = args;
  json_args.push_back("--json");
  const auto resumed = run_cli(json_args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto j = nlohmann::json::parse(resumed.out);
  EXPECT_EQ(j["points_total"], 4);
  EXPECT_EQ(j["points_skipped"].get<std::int64_t>(), after_kill);
  EXPECT_NE(resumed.err.find("left"), std::string::npos) << resumed.err;  // progress with time left
  EXPECT_EQ(count_rows(file, count_sql), 4);
  EXPECT_EQ(count_rows(file, "SELECT count(DISTINCT content_hash) FROM simulations WHERE kind = 'sweep'"), 4);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'settle'"), 1);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulation_motion m JOIN simulations s ON s.id = m.simulation_id "
                             "WHERE s.kind = 'sweep' AND m.axis = 'z'"),
            4);
  for (const auto& p : j["points"]) {
    EXPECT_TRUE(p["results"]["packing_density_bulk_eq8"].is_number()) << p.dump();
    EXPECT_GT(p["vibration_intensity"].get<double>(), 0.0);
  }

  const auto third = run_cli(json_args);
  ASSERT_EQ(third.exit_code, 0) << third.err;
  EXPECT_EQ(nlohmann::json::parse(third.out)["points_skipped"], 4);
  EXPECT_EQ(count_rows(file, count_sql), 4);

  // The report of the sweep: its runs as the lines beside the experiment.
  const auto rep = run_cli({"report", "--db", file, "--series", "grid", "--out", (dir.path / "r.html").string()});
  EXPECT_EQ(rep.exit_code, 0) << rep.err;
  const auto bad = run_cli({"report", "--db", file, "--series", "nope", "--out", (dir.path / "r.html").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no sweep named 'nope'"), std::string::npos) << bad.err;
}

TEST(CliSweep, BadGridIsRefusedBeforeAnythingRuns) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  const auto r = run_cli({"sweep", "--db", file, "--powder", "steel300", "--container", "c30", "--amplitudes-mm",
                          "0.2,-1", "--frequencies-hz", "20"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--amplitudes-mm"), std::string::npos) << r.err;
  const auto p = run_cli({"sweep", "--db", file, "--powder", "nope", "--container", "c30", "--amplitudes-mm", "0.2",
                          "--frequencies-hz", "20"});
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.err.find("powder 'nope' not found"), std::string::npos) << p.err;
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations"), 0);
}

}  // namespace
}  // namespace rigtwin::test
