// run_batch (twin/batch.hpp): `jobs` DEM runs at once on one settled bed, the database touched by
// one thread at a time; stored runs are skipped, each new run is stored when it completes, the
// first failure stops the handing out of runs and is rethrown once the runs in flight are
// stored. Real runs of the small lab: four points of a sweep, one period each at 40-80 Hz.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <set>

#include "rigtwin/db/simulations.hpp"
#include "rigtwin/twin/batch.hpp"
#include "rigtwin/twin/error.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

using test::count_rows;
using test::lab_request;
using test::SettledLab;
using test::small_options;

constexpr const char* cSweepRuns = "SELECT count(*) FROM simulations WHERE kind = 'sweep'";

std::vector<TwinRunRequest> four_points() {
  return {lab_request('z', 0.3e-3, 40.0), lab_request('x', 0.2e-3, 50.0), lab_request('z', 0.1e-3, 60.0),
          lab_request('z', 0.4e-3, 80.0)};
}

struct Recorded {
  std::mutex mutex;  // the callbacks run under the runner's lock; this one guards the test's copy
  std::vector<BatchProgress> progress;
  std::vector<std::size_t> stored;
};

BatchOptions recording(int jobs, Recorded& r) {
  BatchOptions b;
  b.jobs = jobs;
  b.on_progress = [&r](const BatchProgress& p) {
    const std::lock_guard lock(r.mutex);
    r.progress.push_back(p);
  };
  b.on_stored = [&r](std::size_t i, const TwinRunOutcome& o) {
    const std::lock_guard lock(r.mutex);
    EXPECT_GT(o.simulation_id, 0);
    r.stored.push_back(i);
  };
  return b;
}

/// The four requests run with jobs = 2 in a lab of their own, shared by the tests of this suite
/// (ctest runs each test in its own process: this suite's set-up then runs once per test).
class BatchOfFour : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    two = new SettledLab;
    two_progress = new Recorded;
    two_out = run_batch(two->conn(), two->context(), two->bed(), small_options(), four_points(),
                        recording(2, *two_progress));
  }
  static void TearDownTestSuite() {
    delete two;
    delete two_progress;
  }
  static SettledLab* two;
  static Recorded* two_progress;
  static std::vector<TwinRunOutcome> two_out;
};
SettledLab* BatchOfFour::two = nullptr;
Recorded* BatchOfFour::two_progress = nullptr;
std::vector<TwinRunOutcome> BatchOfFour::two_out;

TEST_F(BatchOfFour, EveryOutcomeIsStoredOnceInRequestOrderWithItsOwnMotion) {
  const std::vector<TwinRunRequest> q = four_points();
  ASSERT_EQ(two_out.size(), q.size());
  EXPECT_EQ(count_rows(two->conn(), cSweepRuns), 4);
  std::set<std::int64_t> ids;
  for (std::size_t i = 0; i < q.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "request " << i);
    const TwinRunOutcome& o = two_out[i];
    EXPECT_FALSE(o.reused);
    EXPECT_TRUE(ids.insert(o.simulation_id).second);
    EXPECT_EQ(o.record.content_hash, prepare_run(two->context(), two->bed(), small_options(), q[i]).content_hash);
    const db::SimulationRecord s = db::get_simulation(two->conn(), o.simulation_id, false);
    ASSERT_EQ(s.motion.size(), 1u);
    EXPECT_EQ(s.motion[0].axis, q[i].axes[0].axis);
    EXPECT_EQ(s.motion[0].amplitude_m, q[i].axes[0].amplitude_m);
    EXPECT_EQ(s.motion[0].frequency_hz, q[i].axes[0].frequency_hz);
    EXPECT_EQ(s.result("packing_density_bulk_eq8"), o.record.result("packing_density_bulk_eq8"));
  }
  std::multiset<std::size_t> stored(two_progress->stored.begin(), two_progress->stored.end());
  EXPECT_EQ(stored, (std::multiset<std::size_t>{0, 1, 2, 3}));  // on_stored once per run
}

TEST_F(BatchOfFour, ProgressFractionIsNonDecreasingAndEndsAtOne) {
  const std::vector<BatchProgress>& p = two_progress->progress;
  ASSERT_GE(p.size(), 6u);  // the start, checks of the runs, each store, the end
  EXPECT_EQ(p.front().fraction, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p[i].total, 4u);
    EXPECT_EQ(p[i].stored, 0u);
    EXPECT_GE(p[i].fraction, 0.0);
    EXPECT_LE(p[i].fraction, 1.0);
    if (i > 0) {
      EXPECT_GE(p[i].fraction, p[i - 1].fraction) << "step " << i;
      EXPECT_GE(p[i].finished, p[i - 1].finished) << "step " << i;
      EXPECT_GE(p[i].elapsed_s, p[i - 1].elapsed_s) << "step " << i;
    }
    if (p[i].finished < 4) {
      EXPECT_LT(p[i].fraction, 1.0) << "1 only once every run is stored";
    }
  }
  EXPECT_EQ(p.back().fraction, 1.0);
  EXPECT_EQ(p.back().finished, 4u);
}

TEST_F(BatchOfFour, SecondBatchReusesEveryRunAndStoresNothing) {
  Recorded again;
  const std::vector<TwinRunOutcome> out =
      run_batch(two->conn(), two->context(), two->bed(), small_options(), four_points(), recording(2, again));
  ASSERT_EQ(out.size(), 4u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(out[i].reused) << i;
    EXPECT_EQ(out[i].simulation_id, two_out[i].simulation_id) << i;
  }
  EXPECT_EQ(count_rows(two->conn(), cSweepRuns), 4);
  EXPECT_TRUE(again.stored.empty());
  ASSERT_FALSE(again.progress.empty());
  for (const BatchProgress& p : again.progress) {
    EXPECT_EQ(p.stored, p.total);
    EXPECT_EQ(p.total, 4u);
    EXPECT_EQ(p.finished, 0u);
    EXPECT_EQ(p.fraction, 1.0);
  }
}

// DEM runs are deterministic (docs/sim.md "Determinism": one canonical summation order per
// particle, whatever the threads): the same requests give
// the same results bit for bit whether the batch runs them one or two at a time.
TEST_F(BatchOfFour, ResultsAreIdenticalBitForBitBetweenOneAndTwoJobs) {
  SettledLab one;  // another database, a copy of the same settled bed
  Recorded ignored;
  const std::vector<TwinRunOutcome> one_out =
      run_batch(one.conn(), one.context(), one.bed(), small_options(), four_points(), recording(1, ignored));
  ASSERT_EQ(one_out.size(), two_out.size());
  EXPECT_EQ(count_rows(one.conn(), cSweepRuns), 4);
  for (std::size_t i = 0; i < one_out.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "request " << i);
    const db::SimulationRecord& a = one_out[i].record;
    const db::SimulationRecord& b = two_out[i].record;
    EXPECT_EQ(a.content_hash, b.content_hash);
    ASSERT_TRUE(a.result("packing_density_bulk_eq8").has_value());
    EXPECT_EQ(*a.result("packing_density_bulk_eq8"), *b.result("packing_density_bulk_eq8"));
    ASSERT_EQ(a.results.size(), b.results.size());
    for (std::size_t k = 0; k < a.results.size(); ++k) {
      EXPECT_EQ(a.results[k].key, b.results[k].key);
      const double x = a.results[k].value, y = b.results[k].value;
      EXPECT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << a.results[k].key << ": " << x << " vs " << y;
    }
    ASSERT_EQ(a.series.size(), b.series.size());
    for (std::size_t k = 0; k < a.series.size(); ++k) {
      ASSERT_EQ(a.series[k].values.size(), b.series[k].values.size()) << a.series[k].name;
      for (std::size_t j = 0; j < a.series[k].values.size(); ++j) {
        const double x = a.series[k].values[j], y = b.series[k].values[j];
        EXPECT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << a.series[k].name << "[" << j << "]";
      }
    }
  }
}

/// A request whose scene the DEM core refuses when simulate_run parses it (prepare_run builds
/// the text without checking values): a non-finite amplitude.
TwinRunRequest bad_request() { return lab_request('z', std::numeric_limits<double>::quiet_NaN(), 40.0); }

// jobs = 2, requests [40 Hz, 120 Hz, bad]: the short run finishes first and its worker takes the
// bad one, which fails at once while the 40 Hz run is still in flight; that run is stored, then
// the error is rethrown.
TEST(TwinBatchErrors, FailureIsRethrownAfterTheRunsInFlightAreStored) {
  SettledLab lab;
  const std::vector<TwinRunRequest> q = {lab_request('z', 0.3e-3, 40.0), lab_request('z', 0.3e-3, 120.0),
                                         bad_request()};
  Recorded r;
  try {
    (void)run_batch(lab.conn(), lab.context(), lab.bed(), small_options(), q, recording(2, r));
    ADD_FAILURE() << "no error rethrown";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(count_rows(lab.conn(), cSweepRuns), 2);
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_TRUE(find_stored_run(lab.conn(), prepare_run(lab.context(), lab.bed(), small_options(), q[i]))) << i;
  EXPECT_EQ(std::multiset<std::size_t>(r.stored.begin(), r.stored.end()), (std::multiset<std::size_t>{0, 1}));
}

// jobs = 1, requests [80 Hz, bad, 60 Hz]: the first is stored, the failure stops the batch and
// the third never runs.
TEST(TwinBatchErrors, FirstFailureStopsHandingOutRuns) {
  SettledLab lab;
  const std::vector<TwinRunRequest> q = {lab_request('z', 0.3e-3, 80.0), bad_request(), lab_request('z', 0.3e-3, 60.0)};
  EXPECT_THROW((void)run_batch(lab.conn(), lab.context(), lab.bed(), small_options(), q, BatchOptions{}), InputError);
  EXPECT_EQ(count_rows(lab.conn(), cSweepRuns), 1);
  EXPECT_TRUE(find_stored_run(lab.conn(), prepare_run(lab.context(), lab.bed(), small_options(), q[0])));
  EXPECT_FALSE(find_stored_run(lab.conn(), prepare_run(lab.context(), lab.bed(), small_options(), q[2])));
}

// A request refused by prepare_run (no axis moves) fails the batch before any run starts: every
// request is prepared first.
TEST(TwinBatchErrors, RequestRefusedWhenPreparedStopsTheBatchBeforeAnyRun) {
  SettledLab lab;
  TwinRunRequest none = lab_request('z', 0.3e-3, 80.0);
  none.axes.clear();
  const std::vector<TwinRunRequest> q = {lab_request('z', 0.3e-3, 80.0), none};
  try {
    (void)run_batch(lab.conn(), lab.context(), lab.bed(), small_options(), q, BatchOptions{2, {}, {}});
    ADD_FAILURE() << "no TwinError";
  } catch (const TwinError& e) {
    EXPECT_EQ(e.subject(), Subject::vibration);
  }
  EXPECT_EQ(count_rows(lab.conn(), cSweepRuns), 0);
}

}  // namespace
}  // namespace rigtwin::twin
