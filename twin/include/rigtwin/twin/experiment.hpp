#pragma once
// The twin of one stored experiment: its powder, container, Eq. 8 bed before vibration and the
// measured vibration of its carrying table (vibration.hpp), on the shared settled bed (bed.hpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/point_prediction.hpp"
#include "rigtwin/twin/prediction.hpp"
#include "rigtwin/twin/run.hpp"

namespace rigtwin::twin {

struct ExperimentTwin {
  db::Experiment experiment;
  db::Powder powder;
  db::Container container;
  std::int64_t sensor_run_id = 0;
  SettledBedHandle bed;   ///< replica 0's (beds[0])
  TwinRunOutcome run;     ///< replica 0's (runs[0])
  std::vector<SettledBedHandle> beds;  ///< one per replica
  std::vector<TwinRunOutcome> runs;    ///< one per replica, with their series
  TwinPrediction prediction;           ///< stored (id 0 when `fallback` holds instead)
  /// PredictionRequest::fallback_to_last_reading: no law fitted, so the runs' last reading
  /// stands in (point_prediction.hpp), and no prediction is stored.
  std::optional<LastReading> fallback;
};

/// What a prediction of an experiment needs beyond the twin's options.
struct PredictionRequest {
  /// The vibration duration to extrapolate to; empty: the experiment's stored one (an experiment
  /// stored without one, 0 s, is a TwinError(duration) asking for it).
  std::optional<double> duration_s;
  int jobs = 1;  ///< replicas run at once (threads; each DEM run has ctx.threads)
  TwinProgress on_progress;
  /// Where no law fits the series (TwinError(stop_rule)), use the runs' last reading with
  /// cFallbackPredictionU instead of failing (a calibration's design point must not end the
  /// calibration; its runs are stored either way).
  bool fallback_to_last_reading = false;
};

/// Every input is checked before anything is run or stored: TwinError(experiment) naming what
/// is missing and how to add it (no such experiment, no bed heights before vibration, no
/// complete sensor run of the carrying table, nothing that vibrates), TwinError(replicas) for
/// options.replicas < 1, TwinError(duration) for no vibration duration. Then options.replicas
/// beds (replica_seed) are settled (or reused), vibrated `jobs` at a time, each stored when done,
/// and the prediction (prediction.hpp) is made from their strobe series and stored.
[[nodiscard]] ExperimentTwin twin_experiment(db::Connection& ioDb, const TwinContext& inCtx,
                                             std::int64_t inExperimentId, const TwinOptions& inOptions,
                                             const PredictionRequest& inRequest = {});

/// One twin of twin_experiments: an experiment under its options.
struct ExperimentTwinJob {
  std::int64_t experiment_id = 0;
  TwinOptions options;
};
/// twin_experiment for several experiments (or one experiment under several options: a
/// calibration's design points) at once: every job checked first, then all their beds settled
/// and all their runs run `jobs` at a time in one batch, then each prediction made and stored.
/// In the order of `jobs`.
[[nodiscard]] std::vector<ExperimentTwin> twin_experiments(db::Connection& ioDb, const TwinContext& inCtx,
                                                           const std::vector<ExperimentTwinJob>& inJobs,
                                                           const PredictionRequest& inRequest = {});

}  // namespace rigtwin::twin
