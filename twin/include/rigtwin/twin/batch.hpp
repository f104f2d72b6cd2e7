#pragma once
// Many twin runs on one settled bed, `jobs` at a time (threads, each DEM run single-threaded):
// the runner behind `sweep` and `demo`. Runs already stored (same content hash) are not run
// again, so a killed batch resumes where it stopped; each new run is stored the moment it
// completes. The DEM runs go in parallel; the database is touched by one thread at a time (one
// connection, a mutex), so the caller's connection is all it needs. The first failure stops the
// handing out of runs; the runs in flight finish and are stored, then the failure is rethrown.
#include <cstddef>
#include <functional>
#include <vector>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/run.hpp"

namespace rigtwin::twin {

struct BatchProgress {
  std::size_t total = 0;     ///< runs in the batch
  std::size_t stored = 0;    ///< found stored before the batch started
  std::size_t finished = 0;  ///< run and stored by this batch so far
  double fraction = 0.0;     ///< of the work this batch has to do, in [0, 1]
  double elapsed_s = 0.0;    ///< wall seconds since the batch started
};

struct BatchOptions {
  int jobs = 1;
  /// Called (under the runner's lock, so keep it short) as runs progress.
  std::function<void(const BatchProgress&)> on_progress;
  /// Called (under the lock) when run `index` has been stored by this batch.
  std::function<void(std::size_t index, const TwinRunOutcome&)> on_stored;
};

/// One run of a batch and the settled bed it starts from (replicas start from beds of their own).
struct BatchRun {
  const SettledBedHandle* bed = nullptr;
  TwinRunRequest request;
  /// This run's own options (a calibration's runs differ in their contact parameters); nullptr:
  /// the batch's.
  const TwinOptions* options = nullptr;
};

/// Outcomes in the order of `runs`.
[[nodiscard]] std::vector<TwinRunOutcome> run_batch(db::Connection& ioDb, const TwinContext& inCtx,
                                                    const TwinOptions& inOptions, const std::vector<BatchRun>& inRuns,
                                                    const BatchOptions& inBatch);

/// Every request on the one bed. Outcomes in the order of `requests`.
[[nodiscard]] std::vector<TwinRunOutcome> run_batch(db::Connection& ioDb, const TwinContext& inCtx,
                                                    const SettledBedHandle& inBed, const TwinOptions& inOptions,
                                                    const std::vector<TwinRunRequest>& inRequests,
                                                    const BatchOptions& inBatch);

}  // namespace rigtwin::twin
