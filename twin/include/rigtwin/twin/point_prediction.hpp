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
  /// The part of u that differs from run to run: the replicas' scatter and the extrapolation's
  /// fit, sqrt(u_replicas^2 + u_extrapolation^2) (the fallback's u for a fallback). The rest of u
  /// (the size error, the container correction's model u) is the same for every run of one bed,
  /// so it moves every point of a search together and cannot change which point is best: a
  /// surrogate over points takes u_random as its noise, and the shared part is added back to the
  /// optimum's u.
  double u_random = 0.0;
  std::int64_t simulation_id = 0, prediction_id = 0;  ///< simulation: replica 0's run
  bool reused = false;    ///< its runs were found stored
  bool fallback = false;  ///< no law fitted: the last reading with cFallbackPredictionU
  std::string note;       ///< the prediction line, or why the fallback
};

/// Runs (or reuses) every request on every bed of `beds` (the replicas: beds of their own
/// insertion seed, ensure_settled_beds), `jobs` at a time, and predicts each request at
/// `duration_s` from its replicas (prediction.hpp: their mean, u with their scatter).
[[nodiscard]] std::vector<PointPrediction> predict_points(db::Connection& ioDb, const TwinContext& inCtx,
                                                          const std::vector<SettledBedHandle>& inBeds,
                                                          const TwinOptions& inOptions,
                                                          const std::vector<TwinRunRequest>& inRequests,
                                                          double duration_s, const BatchOptions& inBatch);
/// predict_points on one bed (one replica).
[[nodiscard]] std::vector<PointPrediction> predict_points(db::Connection& ioDb, const TwinContext& inCtx,
                                                          const SettledBedHandle& inBed, const TwinOptions& inOptions,
                                                          const std::vector<TwinRunRequest>& inRequests,
                                                          double duration_s, const BatchOptions& inBatch);

}  // namespace rigtwin::twin
