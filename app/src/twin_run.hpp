#pragma once
// Running the twin: the settled bed of a powder in a (scaled) container is made once and reused
// through its checkpoint (recorded in settled_beds with the file's hash, re-settled when the
// file is gone or changed); each vibration run is identified by a content hash (scene text +
// code version + kind + experiment or sweep) and stored, with its results and time series, in
// one transaction when it completes, so a killed run leaves nothing and a repeated request
// reuses the stored one. Both are used by `twin run`, `sweep` and `demo`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/simulations.hpp"
#include "twin_scene.hpp"

namespace rigtwin::app {

struct TwinContext {
  std::string db_file;
  std::filesystem::path base_dir;  ///< the db's folder; scene paths and output folders are relative to it
  std::string code_version;
  int threads = 1;
};

[[nodiscard]] TwinContext make_twin_context(const std::string& db_file, int threads);
/// "0.1.0+g<commit>": the version a run's content hash includes.
[[nodiscard]] std::string rigtwin_code_version();

struct SettledBedHandle {
  TwinBed bed;
  std::string checkpoint_path;  ///< relative to base_dir
  std::int64_t settle_simulation_id = 0;
  bool reused = false;
  double wall_s = 0.0;
};

/// The bed shared by every twin run of a powder in a container ("settle once"): the powder
/// poured to the mean bed height and Eq. 8 density before vibration of the stored experiments of
/// that powder in that container, fixed when the bed is first settled (later runs re-plan from
/// the stored values, so adding experiments does not change it). `fill` overrides the
/// experiments (height m, density) and makes a bed of its own. Throws InputError when no
/// experiment gives the bed and no `fill` is given, or when the bed does not fit (plan_twin_bed).
[[nodiscard]] TwinBed plan_shared_bed(db::Connection& db, const TwinContext& ctx, const db::Powder& powder,
                                      const db::Container& container, const TwinOptions& options,
                                      std::optional<std::pair<double, double>> fill = std::nullopt);

/// Finds the stored settled bed for this plan (checking the checkpoint file exists and has the
/// recorded hash) or settles it now and records it.
[[nodiscard]] SettledBedHandle ensure_settled_bed(const TwinContext& ctx, const db::Powder& powder,
                                                  const db::Container& container, const TwinBed& bed,
                                                  const TwinOptions& options);

struct TwinRunRequest {
  db::SimulationKind kind = db::SimulationKind::twin;
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> powder_id, container_id;
  std::string series_name;
  std::vector<TwinAxis> axes;
};

/// Progress of one run: fraction of its simulated time done, wall seconds so far.
using TwinProgress = std::function<void(double fraction, double elapsed_s)>;

struct TwinRunOutcome {
  std::int64_t simulation_id = 0;
  bool reused = false;
  db::SimulationRecord record;  ///< as stored (without series when reused)
};

/// The content hash the run would be stored under (to skip done sweep points).
[[nodiscard]] std::string twin_run_hash(const TwinContext& ctx, const SettledBedHandle& bed,
                                        const TwinOptions& options, const TwinRunRequest& request);

/// Reuses the stored run with the same content hash or runs and stores it.
[[nodiscard]] TwinRunOutcome run_twin(const TwinContext& ctx, const SettledBedHandle& bed,
                                      const TwinOptions& options, const TwinRunRequest& request,
                                      const TwinProgress& progress = {});

}  // namespace rigtwin::app

namespace rigtwin::app {

/// A twin of one stored experiment: its powder, container, Eq. 8 bed before vibration and the
/// measured vibration of its carrying table. Every input is checked before anything is run or
/// stored (InputError naming what is missing and how to add it).
struct ExperimentTwin {
  db::Experiment experiment;
  db::Powder powder;
  db::Container container;
  std::int64_t sensor_run_id = 0;
  SettledBedHandle bed;
  TwinRunOutcome run;
};
[[nodiscard]] ExperimentTwin twin_experiment(const TwinContext& ctx, std::int64_t experiment_id,
                                             const TwinOptions& options, const TwinProgress& progress = {});

}  // namespace rigtwin::app
