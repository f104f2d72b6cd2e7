#pragma once
// The twin of one stored experiment: its powder, container, Eq. 8 bed before vibration and the
// measured vibration of its carrying table (vibration.hpp), on the shared settled bed (bed.hpp).
#include <cstdint>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/run.hpp"

namespace rigtwin::twin {

struct ExperimentTwin {
  db::Experiment experiment;
  db::Powder powder;
  db::Container container;
  std::int64_t sensor_run_id = 0;
  SettledBedHandle bed;
  TwinRunOutcome run;
};

/// Every input is checked before anything is run or stored: TwinError(experiment) naming what
/// is missing and how to add it (no such experiment, no bed heights before vibration, no
/// complete sensor run of the carrying table, nothing that vibrates).
[[nodiscard]] ExperimentTwin twin_experiment(db::Connection& ioDb, const TwinContext& inCtx,
                                             std::int64_t inExperimentId, const TwinOptions& inOptions,
                                             const TwinProgress& inProgress = {});

}  // namespace rigtwin::twin
