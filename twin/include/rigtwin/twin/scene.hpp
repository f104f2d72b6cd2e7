#pragma once
// The twin's scene: how an experiment's powder, container and bed become a small DEM scene
// (docs/twin.md "Scaling rule"). The real bed holds ~1e8-1e9 particles, so the twin is the real
// bed scaled geometrically by s < 1 in every length (diameter, fill height, the paper's
// measuring positions A, B, C at 5, 14, 23 mm), while the particles keep their real sizes, mass
// and the measured vibration (A, f, phi are not scaled: they act on the particle scale). s is
// chosen so that the bed holds about `target_particles`, but never so small that the inner
// diameter drops below 20 mean particle radii (the paper's limit against wall effects,
// Section 4.1). The modulus is softened so that the time step fits 0.25 Rayleigh times of the
// smallest particle (the peers' practice; surface energy scaled with it).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/psd.hpp"
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/scene.hpp"

namespace rigtwin::twin {

/// What drives the walls (docs/twin.md "The measured motion"): the fitted sine of each moving
/// axis (Eq. 15), or its measured displacement, low-pass filtered and replayed (drive.hpp).
enum class Drive { sine, series };
/// What the prediction does about the twin's small container: nothing, or the wall-layer map
/// onto the real container (model/wall_layer.hpp, run.cpp).
enum class ContainerCorrection { none, wall_layer };

/// Contact parameters that replace the DEM material's (the catalogue's or the base scene's): the
/// ones a calibration fits (calibration.hpp) and a calibration record carries. Unset: the
/// material's own. The surface energy is the real one; plan_twin_bed scales it with the softened
/// modulus as it scales the catalogue's. They go into the settle scene as well as the vibration
/// scene, so a bed is settled with the friction it is vibrated with (its own content hash).
struct ContactParameters {
  std::optional<double> friction;             ///< sliding mu (Eq. 11's mu_s)
  std::optional<double> rolling_friction;     ///< mu_r (Eq. 14)
  std::optional<double> surface_energy_j_m2;  ///< gamma (JKR), before the softening's scaling
  std::optional<double> restitution;          ///< normal e
  [[nodiscard]] bool empty() const noexcept {
    return !friction && !rolling_friction && !surface_energy_j_m2 && !restitution;
  }
};

struct TwinOptions {
  std::int64_t target_particles = 800;
  std::int64_t max_particles = 20000;
  double min_radii_across = 20.0;  ///< paper Sec. 4.1: inner diameter >= 20 particle radii
  /// The twin's fixed time step; the modulus is softened to fit it. 0: the step rule
  /// (twin_step_rule_s: the smallest particle, falling from the top of the insertion, moves
  /// cStepTravel of its radius per step).
  double dt_s = 0.0;
  /// The cap on the vibration, in periods of the lowest frequency (docs/twin.md "Converged,
  /// then extrapolated"): the twin vibrates until its stroboscopic Eq. 8 series has settled
  /// (settle_window_cycles, settle_tolerance) or until this many cycles.
  double cycles = 30.0;
  double max_vibration_s = 4.0;    ///< cap on the simulated vibration time (s)
  /// The stop rule (model::compaction_settled on the strobe series): two windows of this many
  /// cycles whose means differ by at most settle_tolerance times the readings' scatter.
  /// 0: always vibrate to the cap.
  double settle_window_cycles = 6.0;
  double settle_tolerance = 1.0;
  /// Independent beds per prediction (issue 14 "Error bars from replicas"); each replica is a
  /// bed of its own insertion seed (replica_seed), settled once and reused.
  int replicas = 3;
  /// Which replica this bed is (0-based): the insertion seed is replica_seed(seed, replica).
  int replica = 0;
  Drive drive = Drive::sine;
  /// The series drive's zero-phase low-pass cut-off, in multiples of the axis' fitted frequency
  /// (drive.hpp): 5 keeps the 2nd to 4th harmonics (gain > 0.85) and removes the sensor noise
  /// above, which would otherwise shake the bed at the sampling rate.
  double lowpass_harmonics = 5.0;
  /// The prediction's container correction (the runs always store theirs).
  ContainerCorrection container_correction = ContainerCorrection::wall_layer;
  double settle_s = 0.03;          ///< settle stage limit (stops earlier when at rest)
  double rest_s = 0.01;            ///< rest after the vibration, before measuring (the peers rest)
  std::uint64_t seed = 12345;
  /// --scene BASE: its first material, contact model and fixed time step replace the defaults.
  std::optional<sim::SceneSpec> base;
  /// Replaces the material's contact parameters (a calibration's posterior mean, or calibrate's
  /// trial values).
  ContactParameters contact;
  /// Which calibration record `contact` came from (0: none); for the notes and the run's record.
  std::int64_t calibration_id = 0;
};

/// Everything the settle scene depends on, and the scaled geometry.
struct TwinBed {
  std::string powder_name, container_name, material_key;
  double particle_density_kg_m3 = 0.0;
  double d_mean_m = 0.0, d_min_m = 0.0, d_max_m = 0.0;
  /// The size distribution the scene draws from, its parameters as the scene stores them
  /// (stored_value()); the moments above come from the powder's own.
  std::optional<model::SizeDistribution> psd;
  /// The twin's DEM material: the catalogue's entry for the powder (or the base scene's first
  /// material) with the softened modulus, the scaled surface energy and the powder's density.
  sim::MaterialProps material;
  double youngs_modulus_real_pa = 0.0;   ///< catalogue
  double youngs_modulus_pa = 0.0;        ///< twin (softened)
  double surface_energy_j_m2 = 0.0;      ///< twin (scaled with the modulus)
  double real_diameter_m = 0.0, real_fill_height_m = 0.0;
  double packing_before = 0.0;           ///< Eq. 8 before vibration: sets the particle count
  double scale = 1.0;                    ///< twin length / real length
  double diameter_m = 0.0, height_m = 0.0, fill_height_m = 0.0;
  std::int64_t particle_count = 0;
  double dt_s = 0.0;                     ///< the step its runs take (the modulus is softened for it)
  std::vector<double> slab_heights_m;    ///< 5, 14, 23 mm x scale (A, B, C)
  double slab_thickness_m = 0.0;
  double wall_margin_m = 0.0;
  std::vector<std::string> notes;        ///< what was scaled or softened, and why
  std::string bed_key;                   ///< identifies the shared bed of powder + container (bed.hpp)
};

/// One axis of the twin's container motion (Eq. 15), from the measured vibration or a sweep: the
/// same record the database stores per axis (simulation_motion).
using TwinAxis = db::SimulationAxisMotion;

/// One axis of the vibration as the sampled displacement the scene drives the walls with.
struct TwinMotionSamples {
  std::vector<double> times_s;
  std::vector<double> displacement_m;
};
/// S(t) = A e(t) sin(2 pi f t + phi) (Eq. 15) on [0, length_s], e a C1 envelope that ramps in
/// over the first `ramp_s` and out over the last, so the motion starts and ends at rest.
[[nodiscard]] TwinMotionSamples twin_motion_samples(const TwinAxis& axis, double length_s, double ramp_s);
/// e(t) of twin_motion_samples: (1 - cos(pi u / ramp_s)) / 2 for u = min(t, length_s - t) below
/// ramp_s, else 1 (C1 at both ends). Shared by the sine and the series drive.
[[nodiscard]] double twin_envelope(double t_s, double length_s, double ramp_s) noexcept;

/// One moving axis' measured displacement, for the series drive (drive.hpp): the channel's
/// samples (NaN = missing) on the sensor run's time axis and the steady window its sine was
/// fitted in.
struct MeasuredTrace {
  char axis = 'z';
  std::string channel;             ///< e.g. "top.z", for the errors
  std::vector<double> t_s;         ///< t = 0 at tick 0, as the fitted phase
  std::vector<double> y_m;
  double steady_start_s = 0.0, steady_end_s = 0.0;
};

/// The insertion seed of replica k: `seed` itself for k = 0 (so a one-replica twin is the twin of
/// earlier versions), then seeds far apart in a 64-bit mix (splitmix64 of seed + k), so replicas
/// are independent beds drawn from the same distribution.
[[nodiscard]] std::uint64_t replica_seed(std::uint64_t seed, int replica) noexcept;

/// The model size distribution of a stored powder. Throws InputError("powder", ...) naming the
/// powder and how to give it a PSD when it has none (a measured kind without a table).
[[nodiscard]] model::SizeDistribution powder_distribution(const db::Powder& powder);

/// Random insertion fills the container to this solid fraction before the bed falls.
constexpr double cInsertionSolidFraction = 0.2;
/// The step rule's travel per step: the fraction of the smallest radius r_min that a particle at
/// the reference speed moves in one step. With the modulus softened to 0.25 Rayleigh times of
/// r_min, the impact overlap over r_min depends only on v dt / r_min (Hertz: xi / r ~
/// (v dt / r)^(4/5)), so one fraction keeps the overlap the same for every powder. 0.09 is the
/// twin's measured front (docs/performance.md "The twin's run time against its error"): 4e-6 s on
/// the 30 um demo powder (v dt / r_min = 0.089), largest overlap 0.06-0.085 r in the settle and
/// the vibration, its prediction within the replicas' scatter of 2e-6 s; 5e-6 s broke off in the
/// settle at the 0.2 r overlap limit.
constexpr double cStepTravel = 0.044;
/// The reference speed's floor (m/s): the peak wall speed A 2 pi f of the paper's grid (up to
/// 0.525 mm at 35 Hz: 0.115 m/s) is of this order, so a bed settled once also holds its vibration.
constexpr double cStepRuleMinSpeed_m_s = 0.1;
/// The step rule: dt = cStepTravel r_min / v, v = max(sqrt(2 g h_fall), cStepRuleMinSpeed_m_s),
/// h_fall the top of the insertion (the bed at cInsertionSolidFraction). The fall speed scales
/// with the bed, so the bed's own weight (its overlap at the floor) is covered with it.
[[nodiscard]] double twin_step_rule_s(double d_min_m, double fall_height_m) noexcept;
/// The step rule's reference speed v (m/s) for a fall of `fall_height_m`.
[[nodiscard]] double twin_step_rule_speed_m_s(double fall_height_m) noexcept;

/// The time step asked for: the base scene's fixed step where it gives one, else
/// TwinOptions::dt_s; 0 where neither does (plan_twin_bed then takes the step rule). The bed's
/// own step is TwinBed::dt_s; the modulus is softened for it, so the two agree.
[[nodiscard]] double twin_time_step_s(const TwinOptions& o) noexcept;

/// Plans the scaled bed. Throws InputError naming what does not fit (a container narrower than
/// 20 particle radii, a bed that needs more than max_particles, an unknown material).
[[nodiscard]] TwinBed plan_twin_bed(const db::Powder& powder, const db::Container& container,
                                    double fill_height_m, double packing_before, const TwinOptions& options);

/// A derived value as the twin's scene stores it: rounded to 12 significant digits. Scaled sizes,
/// the softened modulus and the motion samples are computed in full precision and then stored at
/// 12 digits, as the scene text has always held them (readable stored scenes, and DEM runs that
/// are bit for bit those of earlier versions for the same inputs).
[[nodiscard]] double stored_value(double inValue);
/// stored_value of each element.
[[nodiscard]] std::vector<double> stored_values(const std::vector<double>& inValues);

/// The settle scene: random insertion, settle, checkpoint "settled.ckpt". Built as a typed
/// sim::SceneSpec; its text (sim::write_scene) is the stored scene and the content-hash input.
[[nodiscard]] sim::SceneSpec settle_scene(const TwinBed& bed, const TwinOptions& options);
/// The vibration scene: the settled bed from `checkpoint_path` (relative to `base_dir`), a
/// vibrate stage driving each axis with twin_motion_samples (one period of ramp in and out
/// around at most `cycles` periods), measured stroboscopically once per cycle at the upward zero
/// crossing of the reference axis (strobe_phase) and stopped by the settle rule, a rest,
/// measurements at A, B, C and Eq. 8. Throws TwinError(vibration) when no axis moves or the cap
/// leaves no room for the stop rule's two windows. With options.drive == Drive::series each axis
/// replays its measured trace (series_motion_samples, drive.hpp) instead of its sine; the strobe
/// still follows the fitted fundamental's phase. Throws TwinError(drive) when an axis has no
/// trace or its trace cannot be replayed (naming the channel).
[[nodiscard]] sim::SceneSpec vibrate_scene(const TwinBed& bed, const TwinOptions& options,
                                           const std::filesystem::path& base_dir, const std::string& checkpoint_path,
                                           const std::vector<TwinAxis>& axes,
                                           const std::vector<MeasuredTrace>& traces = {});
/// When the twin reads the bed in each cycle (docs/twin.md "Stroboscopic series"): the reference
/// axis is z when it moves, else the moving axis of lowest frequency; the strobe is its upward
/// zero crossing (2 pi f t + phi = 0 mod 2 pi), where the container is back at its rest position
/// with zero acceleration, so the bed rests on the floor under g alone, as when the lab reads the
/// heights. A bed thrown up near the top of the cycle (Gamma > 1) has landed again by then for
/// Gamma below about 3 (completely inelastic bouncing-ball model: landing phase 362 deg at
/// Gamma = 3, Luck & Mehta, Phys. Rev. E 48, 3988, 1993). Times from the stage start.
/// With the stop rule on, the vibration lasts at least this many strobe readings (the compaction
/// fits need 7 for a 4-parameter law with the scatter estimated; one spare).
inline constexpr int cMinStrobeReadings = 8;

struct StrobePlan {
  char axis = 'z';
  double period_s = 0.0;
  double first_s = 0.0;  ///< the first crossing after the ramp in (one period of the lowest frequency)
};
[[nodiscard]] StrobePlan strobe_plan(const std::vector<TwinAxis>& axes);
/// The vibrate stage's length: `cycles` periods of the lowest frequency plus one of ramp in and one
/// of ramp out, capped at max_vibration_s, never below the two ramps.
[[nodiscard]] double vibration_length_s(const TwinOptions& o, double lowest_frequency_hz) noexcept;
/// The fewest stroboscopic readings a prediction fits: the compaction laws' largest parameter
/// count (4, and the scatter) + 2 (model/compaction_law.hpp).
inline constexpr int cMinFitReadings = 7;

/// The scene as text: sim::write_scene with paths relative to `base_dir`.
[[nodiscard]] std::string scene_text(const sim::SceneSpec& scene, const std::filesystem::path& base_dir);

/// What the scaled twin cannot represent (docs/twin.md), for the report and --json.
[[nodiscard]] std::vector<std::string> twin_limitations(const TwinBed& bed, Drive drive = Drive::sine);

}  // namespace rigtwin::twin
