// Crash safety of the twin (issue 7; label "long": each DEM run takes seconds): `rigtwin twin run`
// and `rigtwin sweep` killed with SIGKILL at random moments. After every kill the file passes
// PRAGMA integrity_check and holds only whole simulations (each with its motion and results);
// the next start finishes the job without redoing a stored run or storing one twice.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "record_test_util.hpp"
#include "twin_fixture.hpp"

namespace rigtwin::test {
namespace {

using Clock = std::chrono::steady_clock;

/// Every stored simulation is whole: it has results, and twin/sweep runs have their motion.
void expect_only_whole_simulations(const std::string& file) {
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations s WHERE NOT EXISTS "
                             "(SELECT 1 FROM simulation_results r WHERE r.simulation_id = s.id)"), 0);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations s WHERE s.kind IN ('twin', 'sweep') AND NOT EXISTS "
                             "(SELECT 1 FROM simulation_motion m WHERE m.simulation_id = s.id)"), 0);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE content_hash IS NOT NULL") ,
            count_rows(file, "SELECT count(DISTINCT content_hash) FROM simulations WHERE content_hash IS NOT NULL"));
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM pragma_foreign_key_check"), 0);
}

/// Kills `args` at `kills` random moments in [lo, hi] s after its start, checking the file after
/// each; `between` runs before each start (to note what is stored). Returns the kills that landed.
int kill_repeatedly(const std::vector<std::string>& args, const std::string& file, double lo_s, double hi_s,
                    int kills, std::uint32_t seed, const std::function<void()>& between = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(lo_s, hi_s);
  int landed = 0;
  for (int i = 0; i < kills; ++i) {
    if (between) between();
    const pid_t child = spawn_rigtwin(args);
    std::this_thread::sleep_for(std::chrono::duration<double>(at(rng)));
    ::kill(child, SIGKILL);
    if (wait_exit(child) == 128 + SIGKILL) ++landed;
    EXPECT_EQ(integrity_of(file), "ok") << "after kill " << i + 1;
    expect_only_whole_simulations(file);
  }
  return landed;
}

TEST(TwinCrashSafety, TwinRunKilledAtRandomMomentsStoresOneWholeTwin) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  record_virtual_run(file, 1);
  const auto args = with({"twin", "run", "--db", file, "--experiment", "1"}, small_predict_flags());
  // How long the whole job takes (settling the bed + the twin) bounds the kill times; then start over.
  {
    TempDir probe;
    const std::string pf = (probe.path / "lab.db").string();
    make_twin_lab(pf);
    record_virtual_run(pf, 1);
    const auto t0 = Clock::now();
    const auto probe_run = run_cli(with({"twin", "run", "--db", pf, "--experiment", "1"}, small_predict_flags()));
    ASSERT_EQ(probe_run.exit_code, 0) << probe_run.err;
    const double full_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const int landed = kill_repeatedly(args, file, 0.05 * full_s, 0.95 * full_s, 10, 5);
    EXPECT_GE(landed, 8);
    std::printf("[ figures  ] twin run: %d SIGKILLs within a %.1f s job\n", landed, full_s);
  }
  const auto final_run = run_cli(with({"twin", "run", "--db", file, "--experiment", "1", "--json"}, small_predict_flags()));
  ASSERT_EQ(final_run.exit_code, 0) << final_run.err;
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'twin' AND experiment_id = 1"), 1);
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM settled_beds"), 1);
  expect_only_whole_simulations(file);
  EXPECT_EQ(integrity_of(file), "ok");
}

TEST(TwinCrashSafety, SweepKilledAtRandomMomentsResumesWithoutRedoingOrDuplicatingPoints) {
  TempDir dir;
  const std::string file = (dir.path / "lab.db").string();
  make_twin_lab(file);
  const std::vector<std::string> args = small_grid_sweep_args(file);
  const std::string& count_sql = cGridSweepCountSql;
  double full_s = 0;
  {
    TempDir probe;
    const std::string pf = (probe.path / "lab.db").string();
    make_twin_lab(pf);
    auto probe_args = args;
    probe_args[2] = pf;
    const auto t0 = Clock::now();
    const auto probe_run = run_cli(probe_args);
    ASSERT_EQ(probe_run.exit_code, 0) << probe_run.err;
    full_s = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  // Each kill lands somewhere in a whole sweep's time; points finished before it stay stored, so
  // later attempts start further on (and may finish: then they just skip everything).
  std::int64_t before = 0;
  const int landed = kill_repeatedly(args, file, 0.05 * full_s, 0.6 * full_s, 10, 11, [&] {
    const std::int64_t now = count_rows(file, count_sql);
    EXPECT_GE(now, before);  // nothing stored is ever lost
    before = now;
  });
  const std::int64_t stored = count_rows(file, count_sql);
  auto json_args = args;
  json_args.push_back("--json");
  const auto resumed = run_cli(json_args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto j = nlohmann::json::parse(resumed.out);
  EXPECT_EQ(j["points_total"], 4);
  EXPECT_EQ(j["points_skipped"].get<std::int64_t>(), stored);  // not redone
  EXPECT_EQ(count_rows(file, count_sql), 4);                  // not duplicated
  EXPECT_EQ(count_rows(file, "SELECT count(*) FROM simulations WHERE kind = 'settle'"), 1);
  expect_only_whole_simulations(file);
  std::printf("[ figures  ] sweep: %d SIGKILLs within a %.1f s sweep, %lld of 4 points stored before the resume\n",
              landed, full_s, static_cast<long long>(stored));
}

}  // namespace
}  // namespace rigtwin::test
