#pragma once
// From a scene to a run: SceneSpec -> EngineConfig + particles (random sequential insertion
// here, explicit lists, data files, checkpoints), then the stage runner (settle / vibrate / rest
// with their stop criteria) that takes the measurements on a schedule and writes the outputs.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/sim/checkpoint.hpp"
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/measure.hpp"
#include "rigtwin/sim/radial_profile.hpp"
#include "rigtwin/sim/particles.hpp"
#include "rigtwin/sim/scene.hpp"
#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::sim {

struct BuiltScene {
  EngineConfig config;          ///< motion: none (each stage sets its own)
  ParticleStore particles;
  std::optional<Checkpoint> restart;   ///< insertion method "checkpoint"
  std::vector<std::string> notes;      ///< what was done, for the log (insertion, sizes, ...)
  double mean_diameter_m = 0.0;
};

/// The engine configuration of a scene (no particles), with the container walls and the
/// motion of none.
[[nodiscard]] EngineConfig engine_config(const SceneSpec& scene);

/// Builds config and particles. Random insertion follows peers/gen_init.py: sizes from the PSD
/// (seeded), largest first, centres uniform in the insertion cylinder (radius R - r_i - c,
/// z in [z_min + r_i + c, z_top - r_i], the top set by the fill fraction), no overlaps.
/// Throws InputError("insertion", ...) when a particle cannot be placed.
[[nodiscard]] BuiltScene build_scene(const SceneSpec& scene);

/// Spheres of a particle store as separate x, y, z, r arrays (for measure.hpp).
struct SphereArrays {
  std::vector<double> x, y, z, r;
  [[nodiscard]] SphereSpan span() const { return {x, y, z, r}; }
};
[[nodiscard]] SphereArrays sphere_arrays(const ParticleStore& p);

/// The measurements of the issue ("Measurements, as the experiment measures").
struct Measurements {
  std::vector<SlabResult> slabs;            ///< at scene.measure.slab_heights_m
  std::vector<bool> slab_below_surface;     ///< slab top under the bed surface (else partly empty)
  std::optional<PeerRegionResult> peer;
  std::optional<BulkDensityResult> bulk;
  double coordination_number = 0.0;          ///< 2 N_c / N from the engine's contacts
  double coordination_number_interior = 0.0; ///< particles with centres in the peer region
  double surface_z_m = 0.0;                  ///< 99th percentile of centre heights
};
[[nodiscard]] Measurements measure_bed(const Simulation& sim, const SceneSpec& scene, double mean_diameter_m);
/// The bed's radial profile (radial_profile.hpp) about the side wall's present axis, in shells of
/// `shell_width_m`, over the heights clear of the floor and free-surface layers: from the floor +
/// `layer_m` to the 99th percentile of centre heights - `layer_m`. Empty (no shells) when the bed
/// is too shallow for that range or holds no particle.
[[nodiscard]] RadialProfile measure_radial_profile(const Simulation& sim, const SceneSpec& scene, double layer_m,
                                                   double shell_width_m);

/// One stroboscopic measurement of a vibrate stage (StageSpec::strobe_period_s).
struct StrobeSample {
  double t_s = 0.0;            ///< simulation time
  double stage_time_s = 0.0;   ///< since the stage start
  Measurements bed;
};

struct StageReport {
  std::string name;
  std::string kind;
  std::int64_t steps = 0;
  double start_time_s = 0.0;
  double end_time_s = 0.0;
  std::string stop_reason;
  double kinetic_energy_j = 0.0;
  double packing_fraction = 0.0;   ///< peer region at the end (NaN if not measurable)
  std::vector<StrobeSample> strobe;  ///< vibrate stages with a strobe
  /// The strobe stop rule ended the stage (the series settled), as opposed to max_time_s.
  bool settled = false;
  double settle_statistic = std::numeric_limits<double>::quiet_NaN();  ///< the rule's last reading
};

/// Where a run stands at one of its stage checks (every stage's check_interval_s), for callers
/// that measure along the way (the twin's A/B/C time series) or report progress.
struct StageCheck {
  std::size_t stage_index = 0;
  const StageSpec* stage = nullptr;
  double stage_start_s = 0.0;
  std::int64_t steps_done = 0;     ///< in this stage
  std::int64_t max_steps = 0;      ///< this stage's limit (it may stop earlier)
  double mean_diameter_m = 0.0;    ///< of the bed, as measure_bed() wants it
};

struct RunOptions {
  std::filesystem::path out_dir;   ///< empty: write no files
  int threads = 0;                 ///< > 0 overrides the scene
  /// Called after every stage check (before the stop criteria), on the calling thread. It may
  /// read the simulation (e.g. measure_bed) but not change it; an exception it throws ends the run.
  std::function<void(const Simulation&, const StageCheck&)> on_check{};
  /// Called once with the final state, after the last stage and its outputs, on the calling
  /// thread (the Python module's run_scene copies the particles out here). Read only.
  std::function<void(const Simulation&)> on_finish{};
};

struct RunReport {
  std::string scene_name;
  std::size_t particles = 0;
  std::int64_t steps = 0;
  double simulated_time_s = 0.0;
  double wall_time_s = 0.0;
  double particle_steps_per_s = 0.0;
  double dt_s = 0.0;
  std::string dt_reason;
  int threads = 1;
  std::vector<PhysicsTerm> physics;
  double kinetic_energy_j = 0.0;
  double max_overlap_over_radius = 0.0;   ///< at the end of the run
  double peak_overlap_over_radius = 0.0;  ///< the largest over the whole run (every step)
  std::size_t particles_lost = 0;
  std::size_t memory_bytes = 0;
  std::vector<StageReport> stages;
  Measurements measurements;
  std::vector<std::string> notes;
  std::vector<std::filesystem::path> files;   ///< outputs written
};

/// Runs every stage of the scene. Outputs (when opts.out_dir is set): series.csv, final.dump
/// (+ frames at dump_interval_s), particles_final.vtk / container_final.vtk (+ frames),
/// particles_final.csv (when output.final_state_csv), stage checkpoints.
/// Throws InstabilityError from the engine and InputError for bad input.
[[nodiscard]] RunReport run_scene(const SceneSpec& scene, const RunOptions& opts);

}  // namespace rigtwin::sim
