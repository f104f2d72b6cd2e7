#pragma once
// The twin's predicted density for vibrations that no experiment has had (issue 15 "optimize"):
// each (A, f) point a run on the shared settled bed of a powder in a container (kind sweep, one
// batch, batch.hpp), then its prediction (prediction.hpp: the strobe series fitted and
// extrapolated to the duration, the container correction and the size error in u), stored
// without an experiment. A run whose series no law fits and which did not settle (a bed that
// hardly moves at Gamma << 1 or one that is still compacting at its cap without curvature) is
// predicted by its last reading with the fallback u below, and says so.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/batch.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/run.hpp"

namespace rigtwin::twin {

/// The u given to a run's last container-corrected reading where no law fits: twice the layer
/// model's u (run.hpp, cWallLayerModelU), as large as the biggest extrapolation seen on the
/// demo powder's 30-cycle runs (docs/twin.md "Converged, then extrapolated").
inline constexpr double cFallbackPredictionU = 2.0 * cWallLayerModelU;

/// The fallback where no law fits: the mean of the runs' last readings (container-corrected
/// where `correction` says) with cFallbackPredictionU; nullopt when a run has no such reading.
struct LastReading {
  double value = 0.0, u = 0.0;
  std::string note;
};
[[nodiscard]] std::optional<LastReading> last_reading(const std::vector<db::SimulationRecord>& runs,
                                                     ContainerCorrection correction, const std::string& why);

struct PointPrediction {
  double value = 0.0, u = 0.0;
  std::int64_t simulation_id = 0, prediction_id = 0;
  bool reused = false;    ///< its run was found stored
  bool fallback = false;  ///< no law fitted: the last reading with cFallbackPredictionU
  std::string note;       ///< the prediction line, or why the fallback
};

/// Runs (or reuses) every request on `bed` `jobs` at a time and predicts each at `duration_s`.
[[nodiscard]] std::vector<PointPrediction> predict_points(db::Connection& ioDb, const TwinContext& inCtx,
                                                          const SettledBedHandle& inBed, const TwinOptions& inOptions,
                                                          const std::vector<TwinRunRequest>& inRequests,
                                                          double duration_s, const BatchOptions& inBatch);

}  // namespace rigtwin::twin
