#pragma once
// One twin run: a vibration of a settled bed, identified by a content hash (scene text + code
// version + kind + experiment or sweep) and stored, with its results and time series, in one
// transaction when it completes, so a killed run leaves nothing and a repeated request reuses
// the stored one. The three phases are separate so that a batch (batch.hpp) runs the DEM part of
// several runs at once while only one thread at a time touches the database:
//   prepare_run (no I/O) -> find_stored_run (db) -> simulate_run (DEM, no db) -> store_run (db).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/context.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

/// The stored series of the stroboscopic Eq. 8 bulk density (t_s from the vibration start), the
/// input of the prediction (prediction.hpp). Beside it: "strobe_packing_density_bulk_eq8_u" and
/// "strobe_packing_density_a" / "_b" / "_c".
inline constexpr const char* cStrobeBulkSeries = "strobe_packing_density_bulk_eq8";
/// The run's Eq. 8 reading after the rest mapped onto the real container (model/wall_layer.hpp),
/// and that minus the raw reading.
inline constexpr const char* cContainerCorrectedResult = "packing_density_bulk_eq8_container";
inline constexpr const char* cContainerCorrectionResult = "container_correction";
/// The container correction's layer: shells nearer a wall, the floor or the free surface than
/// this many mean diameters are the layer. Next to a flat wall the solid fraction oscillates with
/// a period of about d and decays over a few d (Mueller, Powder Technol. 72, 269, 1992, for
/// monosized spheres; a size spread damps it sooner). A twin at the 20-radii limit holds 5 d from
/// wall to axis, so 2 d is the thickest layer that leaves it a core; what ordering remains beyond
/// it counts as core. The profile's shell width is a quarter diameter.
inline constexpr double cWallLayerDiameters = 2.0;
/// The layer model's own standard uncertainty, added to the prediction's u with the correction:
/// the largest miss measured between simulated containers of 10, 20 and 40 d (0.0101, 20 d
/// mapped onto 40 d; tests/sim/wall_layer_long_test.cpp, docs/twin.md "The container's size").
inline constexpr double cWallLayerModelU = 0.010;
inline constexpr double cProfileShellDiameters = 0.25;

struct TwinRunRequest {
  db::SimulationKind kind = db::SimulationKind::twin;
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> powder_id, container_id;
  std::string series_name;
  std::vector<TwinAxis> axes;
  /// The measured displacement per moving axis, replayed when TwinOptions::drive is series.
  std::vector<MeasuredTrace> traces;
};

/// Progress of one run: fraction of its simulated time done, wall seconds so far.
using TwinProgress = std::function<void(double fraction, double elapsed_s)>;

struct TwinRunOutcome {
  std::int64_t simulation_id = 0;
  bool reused = false;
  db::SimulationRecord record;  ///< as stored (without series when reused)
};

/// A run ready to go: its scene text (the stored scene) and its content hash.
struct PreparedRun {
  TwinRunRequest request;
  std::string scene_text;
  std::string content_hash;
};

/// Builds the vibration scene and its hash. Throws TwinError(vibration) when no axis moves.
[[nodiscard]] PreparedRun prepare_run(const TwinContext& inCtx, const SettledBedHandle& inBed,
                                      const TwinOptions& inOptions, const TwinRunRequest& inRequest);
/// The stored run with the same content hash, if any (its record without series).
[[nodiscard]] std::optional<TwinRunOutcome> find_stored_run(db::Connection& ioDb, const PreparedRun& inRun);
/// Runs the DEM part; touches no database. The record is complete but not yet stored (id 0).
[[nodiscard]] db::SimulationRecord simulate_run(const TwinContext& inCtx, const SettledBedHandle& inBed,
                                                const TwinOptions& inOptions, const PreparedRun& inRun,
                                                const TwinProgress& inProgress = {});
/// Stores the record (one transaction); sets and returns its id.
std::int64_t store_run(db::Connection& ioDb, db::SimulationRecord& ioRecord);

/// The four phases in a row: reuses the stored run or runs and stores it.
[[nodiscard]] TwinRunOutcome run_twin(db::Connection& ioDb, const TwinContext& inCtx, const SettledBedHandle& inBed,
                                      const TwinOptions& inOptions, const TwinRunRequest& inRequest,
                                      const TwinProgress& inProgress = {});

}  // namespace rigtwin::twin
