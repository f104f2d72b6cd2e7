#pragma once
// A small lab database for the twin CLI tests, made through the db API and the real binary: a
// 300 um mono powder in a 30 mm container filled 10 mm high (the scaled twin then holds ~275
// particles at the 20-radii limit, so a run takes a few seconds), one experiment with Eq. 8
// heights, and a virtual-rig sensor run of its top table (x and z at 20 Hz, 0.3 mm).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <string>
#include <thread>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {

inline std::int64_t add_twin_experiment(db::Connection& conn, const std::string& powder, const std::string& container,
                                        double mass_kg = 0.031) {
  const double height_mm = 10.0;
  db::ExperimentInput in;
  in.powder = powder;
  in.container = container;
  in.powder_mass_kg = mass_kg;  // 0.031 kg: phi ~ 0.55 at 10 mm in 30 mm
  in.inverter_frequency_hz = {20.0, 0.0, 20.0};
  in.eccentric_setting = {40.0, 0.0, 40.0};
  in.vibration_duration_s = 30.0;
  for (int i = 0; i < 10; ++i) {
    in.heights_before_m.push_back(height_mm * 1e-3 * (1.0 + 0.001 * i));
    in.heights_after_m.push_back(height_mm * 0.95e-3);
  }
  return db::add_experiment(conn, in);
}

inline void make_twin_lab(const std::string& file) {
  db::Connection conn = db::open_database(file);
  db::ensure_default_rig(conn);
  db::Powder p;
  p.name = "steel300";
  p.material_key = "316L";
  p.particle_density_kg_m3 = 7980.0;
  p.psd_kind = db::PsdKind::mono;
  p.psd_diameter_m = 300e-6;
  db::add_powder(conn, p);
  db::Container c;
  c.name = "c30";
  c.inner_diameter_m = 30e-3;
  c.height_m = 60e-3;
  db::add_container(conn, c);
  ASSERT_EQ(add_twin_experiment(conn, "steel300", "c30"), 1);
}

/// Records a virtual-rig run of `channels` for experiment `id` through the CLI.
inline void record_virtual_run(const std::string& file, std::int64_t id, const std::string& channels = "top.x,top.z") {
  const auto r = run_cli({"daq", "record", "--db", file, "--experiment", std::to_string(id), "--quiet", "--source",
                          "virtual:?channels=" + channels +
                              "&fx=20&fz=20&ax_mm=0.3&az_mm=0.3&noise_mm=0.002&rate_hz=2000&duration_s=1.5&seed=3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

inline std::int64_t count_rows(const std::string& file, const std::string& sql) {
  db::Connection conn(file, db::OpenMode::read_only);
  db::Statement st = conn.prepare(sql);
  st.step();
  return st.column_int64(0);
}

/// SIGKILLs `pid` (a spawned rigtwin) once `count_sql` counts at least one row in `file` (or after
/// 300 s: an instrumented build is slow), reaps it and returns that count: the kill-and-resume tests' one moment.
inline std::int64_t kill_once_stored(pid_t pid, const std::string& file, const std::string& count_sql) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  std::int64_t stored = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      stored = count_rows(file, count_sql);
    } catch (const std::exception&) {
      continue;  // not migrated yet
    }
    if (stored >= 1) break;
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return stored;
}

/// Flags that keep a twin run to a few seconds.
/// Small sweep points: one cycle, no stop rule.
inline std::vector<std::string> small_twin_flags() {
  return {"--particles", "150", "--cycles", "1", "--settle-window-cycles", "0"};
}
/// The smallest twin that predicts: 8 cycles (~9 strobe readings, the fits need 7), one replica.
/// The step is pinned (2e-6 s, the default before the step rule): these beds' short series were
/// chosen to be fittable at it; the step rule's own test is tests/twin/scaling_rule_test.cpp.
inline std::vector<std::string> small_predict_flags() {
  return {"--particles", "150", "--cycles", "8", "--settle-window-cycles", "0", "--replicas", "1", "--dt-s", "2e-6"};
}

/// The 2 x 2 sweep "grid" of the twin lab (make_twin_lab) that the resume and kill tests run,
/// and the query counting its stored points.
inline std::vector<std::string> small_grid_sweep_args(const std::string& file) {
  std::vector<std::string> args = {"sweep", "--db", file, "--powder", "steel300", "--container", "c30",
                                   "--amplitudes-mm", "0.2,0.4", "--frequencies-hz", "25,40", "--axes", "z",
                                   "--jobs", "2", "--name", "grid"};
  const auto small = small_twin_flags();
  args.insert(args.end(), small.begin(), small.end());
  return args;
}
inline const std::string cGridSweepCountSql = "SELECT count(*) FROM simulations WHERE kind = 'sweep' AND series_name = 'grid'";

}  // namespace rigtwin::test
