// Content-hash reuse (twin/bed.hpp, twin/run.hpp; docs/twin.md "What a twin run does", steps 2
// and 5): the settled bed is made once per powder and container and made again when its
// checkpoint is missing or changed; a twin run is identified by kind, scene text, code version
// and experiment or sweep name, stored once, and found again. Real SQLite files, real DEM runs
// of the small lab (a few hundred particles, one period at 40 Hz).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <numbers>
#include <set>

#include "rigtwin/db/simulations.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/run.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

namespace fs = std::filesystem;
using test::count_rows;
using test::lab_request;
using test::SettledLab;
using test::small_options;

constexpr const char* cSettledBeds = "SELECT count(*) FROM settled_beds";
constexpr const char* cSettleRuns = "SELECT count(*) FROM simulations WHERE kind = 'settle'";
constexpr const char* cVibrationRuns = "SELECT count(*) FROM simulations WHERE kind != 'settle'";

TEST(TwinSettledBed, SettlesOnceThenReusesTheCheckpoint) {
  test::LabDir dir;
  db::Connection conn = db::open_database((dir.path / "lab.db").string());
  test::make_lab(conn);
  const TwinContext ctx = test::lab_context(dir.path);

  const SettledBedHandle first = SettledLab::settle(conn, ctx);
  EXPECT_FALSE(first.reused);
  EXPECT_GT(first.settle_simulation_id, 0);
  EXPECT_TRUE(fs::exists(dir.path / first.checkpoint_path)) << first.checkpoint_path;
  EXPECT_TRUE(fs::path(first.checkpoint_path).is_relative());
  EXPECT_EQ(count_rows(conn, cSettledBeds), 1);
  EXPECT_EQ(count_rows(conn, cSettleRuns), 1);
  const db::SimulationRecord settle = db::get_simulation(conn, first.settle_simulation_id, false);
  EXPECT_EQ(settle.kind, db::SimulationKind::settle);
  EXPECT_EQ(settle.particle_count, first.bed.particle_count);
  // The nominal fill of the stored experiment (mean of 10.00 .. 10.09 mm) is kept with it.
  EXPECT_NEAR(*settle.result("real_fill_height_m"), 10.045e-3, 1e-12);

  const SettledBedHandle again = SettledLab::settle(conn, ctx);
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(again.checkpoint_path, first.checkpoint_path);
  EXPECT_EQ(again.settle_simulation_id, first.settle_simulation_id);
  EXPECT_EQ(count_rows(conn, cSettledBeds), 1);
  EXPECT_EQ(count_rows(conn, cSettleRuns), 1);
}

TEST(TwinSettledBed, AlteredOrMissingCheckpointIsSettledAgain) {
  SettledLab lab;  // a copy of a settled lab: found stored
  ASSERT_TRUE(lab.bed().reused);
  const fs::path ckpt = lab.dir() / lab.bed().checkpoint_path;
  const std::string hash = db::file_content_hash(ckpt);
  {
    std::ofstream out(ckpt, std::ios::binary | std::ios::app);
    out << 'x';
  }
  ASSERT_NE(db::file_content_hash(ckpt), hash);
  const SettledBedHandle altered = SettledLab::settle(lab.conn(), lab.context());
  EXPECT_FALSE(altered.reused);
  // Settled again from the same scene and seed: the same bed, byte for byte (docs/twin.md).
  EXPECT_EQ(db::file_content_hash(lab.dir() / altered.checkpoint_path), hash);
  EXPECT_EQ(count_rows(lab.conn(), cSettledBeds), 1);

  fs::remove(lab.dir() / altered.checkpoint_path);
  const SettledBedHandle missing = SettledLab::settle(lab.conn(), lab.context());
  EXPECT_FALSE(missing.reused);
  EXPECT_TRUE(fs::exists(lab.dir() / missing.checkpoint_path));
  EXPECT_TRUE(SettledLab::settle(lab.conn(), lab.context()).reused);
  EXPECT_EQ(count_rows(lab.conn(), cSettledBeds), 1);
  EXPECT_EQ(count_rows(lab.conn(), cSettleRuns), 1);  // the same settle run (same content hash)
}

// The hash identifies kind + scene text + code version + experiment or sweep name; nothing
// else about the request (prepare_run does no I/O, so no DEM run is needed here).
TEST(TwinRunHash, ChangesWithSeriesExperimentKindAndCodeVersionOnly) {
  SettledLab lab;
  const TwinContext ctx = lab.context();
  const TwinRunRequest base = lab_request('z', 0.3e-3, 40.0);
  const PreparedRun p = prepare_run(ctx, lab.bed(), small_options(), base);
  EXPECT_EQ(p.content_hash.size(), 16u);
  EXPECT_EQ(prepare_run(ctx, lab.bed(), small_options(), base).content_hash, p.content_hash);

  std::set<std::string> hashes{p.content_hash};
  TwinRunRequest other_series = base;
  other_series.series_name = "lab2";
  TwinRunRequest with_experiment = base;
  with_experiment.experiment_id = 1;
  TwinRunRequest other_experiment = base;
  other_experiment.experiment_id = 2;
  TwinRunRequest twin_kind = base;
  twin_kind.kind = db::SimulationKind::twin;
  for (const TwinRunRequest& q : {other_series, with_experiment, other_experiment, twin_kind}) {
    const PreparedRun r = prepare_run(ctx, lab.bed(), small_options(), q);
    EXPECT_EQ(r.scene_text, p.scene_text) << "only the identity differs, not the scene";
    EXPECT_TRUE(hashes.insert(r.content_hash).second) << "hash " << r.content_hash << " seen before";
  }
  TwinContext next_build = ctx;
  next_build.code_version = "0.0.0+gother";
  EXPECT_TRUE(hashes.insert(prepare_run(next_build, lab.bed(), small_options(), base).content_hash).second);
  // Ids of the powder and container are not part of it (the scene is), nor the run's threads.
  TwinRunRequest no_ids = base;
  no_ids.powder_id.reset();
  TwinContext threads = ctx;
  threads.threads = 2;
  EXPECT_EQ(prepare_run(threads, lab.bed(), small_options(), no_ids).content_hash, p.content_hash);
  // Another motion is another scene.
  EXPECT_TRUE(hashes.insert(prepare_run(ctx, lab.bed(), small_options(), lab_request('z', 0.3e-3, 41.0)).content_hash)
                  .second);
}

TEST(TwinPrepareRun, RequestWithoutAxesIsRefused) {
  SettledLab lab;
  TwinRunRequest q = lab_request('z', 0.3e-3, 40.0);
  q.axes.clear();
  try {
    (void)prepare_run(lab.context(), lab.bed(), small_options(), q);
    ADD_FAILURE() << "no TwinError";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::vibration);
  }
}

// An axis with f = 0 does not move (Eq. 15: S = A sin(phi) is a constant) and has no period to
// size the vibration by; prepare_run must refuse it like a request without axes. It hangs
// today: the period 1/f is inf, so the motion's sample step 1/(64 f) is inf and the count
// ceil(length / step) = ceil(inf / inf) = NaN, cast to size_t (undefined behaviour; in practice
// ~1e19), and twin_motion_samples (twin/src/scene.cpp) loops that often. Run in a child with a 3 s
// alarm, so the hang fails this test instead of stalling the suite.
TEST(TwinPrepareRun, AxisWithZeroFrequencyIsRefusedNotHung) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  SettledLab lab;
  const TwinRunRequest q = lab_request('z', 0.3e-3, 0.0);
  EXPECT_EXIT(
      {
        ::alarm(3);
        int code = 1;  // prepared: not refused
        try {
          (void)prepare_run(lab.context(), lab.bed(), small_options(), q);
        } catch (const TwinError& e) {
          code = e.subject() == Subject::vibration ? 0 : 2;
        } catch (...) {
          code = 3;
        }
        std::_Exit(code);
      },
      ::testing::ExitedWithCode(0), "");
}

/// One twin run of experiment 1 stored by run_twin, shared by the tests below.
class StoredTwinRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    lab = new SettledLab;
    request = lab_request('z', 0.3e-3, 40.0, db::SimulationKind::twin, "");
    request.experiment_id = 1;
    first = new TwinRunOutcome(run_twin(lab->conn(), lab->context(), lab->bed(), small_options(), request));
  }
  static void TearDownTestSuite() {
    delete first;
    delete lab;
  }
  static SettledLab* lab;
  static TwinRunRequest request;
  static TwinRunOutcome* first;
};
SettledLab* StoredTwinRun::lab = nullptr;
TwinRunRequest StoredTwinRun::request;
TwinRunOutcome* StoredTwinRun::first = nullptr;

TEST_F(StoredTwinRun, FirstRequestRunsAndStoresOneSimulation) {
  EXPECT_FALSE(first->reused);
  EXPECT_GT(first->simulation_id, 0);
  EXPECT_EQ(first->record.id, first->simulation_id);
  EXPECT_EQ(count_rows(lab->conn(), cVibrationRuns), 1);
  const db::SimulationRecord s = db::get_simulation(lab->conn(), first->simulation_id, false);
  EXPECT_EQ(s.kind, db::SimulationKind::twin);
  EXPECT_EQ(s.experiment_id, std::optional<std::int64_t>(1));
  EXPECT_EQ(s.code_version, lab->context().code_version);
  ASSERT_EQ(s.motion.size(), 1u);
  EXPECT_EQ(s.motion[0].axis, 'z');
  EXPECT_EQ(s.motion[0].amplitude_m, 0.3e-3);
  EXPECT_EQ(s.motion[0].frequency_hz, 40.0);
  // Gamma = A (2 pi f)^2 / g (Eq. 17) of the one axis.
  EXPECT_NEAR(*s.result("vibration_intensity"), 0.3e-3 * std::pow(2.0 * std::numbers::pi * 40.0, 2) / 9.81, 1e-3);
  const auto bulk = s.result("packing_density_bulk_eq8");
  ASSERT_TRUE(bulk.has_value());
  EXPECT_GT(*bulk, 0.4);
  EXPECT_LT(*bulk, 0.74);  // below the densest sphere packing
  EXPECT_EQ(*s.result("particles_lost"), 0.0);
}

TEST_F(StoredTwinRun, SameRequestAgainIsReusedWithoutANewRow) {
  const TwinRunOutcome again = run_twin(lab->conn(), lab->context(), lab->bed(), small_options(), request);
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(again.simulation_id, first->simulation_id);
  EXPECT_EQ(again.record.result("packing_density_bulk_eq8"), first->record.result("packing_density_bulk_eq8"));
  EXPECT_EQ(count_rows(lab->conn(), cVibrationRuns), 1);
}

TEST_F(StoredTwinRun, FindStoredRunFindsExactlyWhatRunTwinStored) {
  const PreparedRun p = prepare_run(lab->context(), lab->bed(), small_options(), request);
  const std::optional<TwinRunOutcome> found = find_stored_run(lab->conn(), p);
  ASSERT_TRUE(found.has_value());
  EXPECT_TRUE(found->reused);
  EXPECT_EQ(found->simulation_id, first->simulation_id);
  EXPECT_EQ(found->record.content_hash, p.content_hash);
  EXPECT_EQ(found->record.scene_text, p.scene_text);
  EXPECT_TRUE(found->record.series.empty());  // without series
  TwinRunRequest other = request;
  other.experiment_id = 2;  // the same scene for another experiment: not this run
  EXPECT_FALSE(find_stored_run(lab->conn(), prepare_run(lab->context(), lab->bed(), small_options(), other)));
  TwinContext other_build = lab->context();
  other_build.code_version = "0.0.0+gother";
  EXPECT_FALSE(find_stored_run(lab->conn(), prepare_run(other_build, lab->bed(), small_options(), request)));
}

bool same_value(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// simulate_run touches no database: the lab's file is moved away while it runs (a connection
// opened by name would create a new, empty lab.db); the record is then stored with store_run and
// read back with its results and series, value for value (NaN as NULL -> NaN).
TEST(TwinRunPhases, SimulateRunNeedsNoDatabaseAndStoreRunRoundTrips) {
  SettledLab lab;
  const SettledBedHandle bed = lab.bed();
  const PreparedRun p = prepare_run(lab.context(), bed, small_options(), lab_request('z', 0.2e-3, 50.0));
  lab.close();
  const fs::path away = lab.dir() / "lab.db.away";
  fs::rename(lab.db_file(), away);
  const std::string hash_before = db::file_content_hash(away);
  db::SimulationRecord r = simulate_run(lab.context(), bed, small_options(), p);
  EXPECT_FALSE(fs::exists(lab.db_file()));
  EXPECT_EQ(db::file_content_hash(away), hash_before);
  EXPECT_EQ(r.id, 0);
  EXPECT_EQ(r.content_hash, p.content_hash);
  EXPECT_EQ(r.series_name, "lab");
  ASSERT_FALSE(r.series.empty());
  EXPECT_TRUE(fs::is_directory(lab.dir() / r.output_dir)) << r.output_dir;

  fs::rename(away, lab.db_file());
  lab.reopen();
  const std::int64_t id = store_run(lab.conn(), r);
  EXPECT_GT(id, 0);
  EXPECT_EQ(r.id, id);
  EXPECT_EQ(find_stored_run(lab.conn(), p)->simulation_id, id);
  const db::SimulationRecord back = db::get_simulation(lab.conn(), id, true);
  EXPECT_EQ(back.scene_text, r.scene_text);
  EXPECT_EQ(back.particle_count, r.particle_count);
  ASSERT_EQ(back.results.size(), r.results.size());
  for (const auto& res : r.results) {
    const auto v = back.result(res.key);
    if (std::isnan(res.value)) {
      EXPECT_FALSE(v.has_value()) << res.key;
    } else {
      ASSERT_TRUE(v.has_value()) << res.key;
      EXPECT_EQ(*v, res.value) << res.key;
    }
  }
  ASSERT_EQ(back.series.size(), r.series.size());
  for (const auto& s : r.series) {
    const auto it = std::find_if(back.series.begin(), back.series.end(), [&](const auto& b) { return b.name == s.name; });
    ASSERT_NE(it, back.series.end()) << s.name;
    ASSERT_EQ(it->t_s.size(), s.t_s.size()) << s.name;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      EXPECT_EQ(it->t_s[i], s.t_s[i]) << s.name << "[" << i << "]";
      EXPECT_TRUE(same_value(it->values[i], s.values[i])) << s.name << "[" << i << "]";
    }
  }
}

}  // namespace
}  // namespace rigtwin::twin
