#pragma once
// Simulations stored beside the experiments (issue 5 "Twin runs"): a DEM run's scene text, code
// version, seed, threads, time step, wall time and physics terms (active / skipped), its final
// results (packing density at the paper's positions A, B, C and the Eq. 8 bulk density, keyed
// values with units), their time series, and the vibration it was driven with, all written in one
// transaction so a failed or killed run leaves nothing behind. A run is identified by a content
// hash (scene text + code version + what it is for), so a repeated request reuses it instead of
// running again. Settled beds (checkpoints shared by every run of a powder in a container) are
// recorded with the hash of the checkpoint file, so a missing or changed file is detected.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

enum class SimulationKind { settle, twin, sweep };
[[nodiscard]] std::string_view to_string(SimulationKind kind) noexcept;
/// Throws InputError("kind", ...) for anything but settle / twin / sweep.
[[nodiscard]] SimulationKind simulation_kind_from_string(std::string_view text);

/// One axis of the container motion, S = A sin(2 pi f t + phi) (Eq. 15).
struct SimulationAxisMotion {
  char axis = 'z';
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
};

/// A final result: `key` names the quantity and ends in its unit where it has one
/// ("bed_height_m"); `unit` repeats the unit ("m"; "" for fractions).
struct SimulationResult {
  std::string key;
  double value = 0.0;  ///< NaN is stored as NULL (not measurable, e.g. a slab above the bed)
  std::string unit;
};

/// A named time series (e.g. "packing_density_bulk_eq8") sampled at t_s.
struct SimulationSeries {
  std::string name;
  std::vector<double> t_s;
  std::vector<double> values;  ///< NaN stored as NULL
};

struct SimulationRecord {
  std::int64_t id = 0;                       ///< set by insert_simulation
  SimulationKind kind = SimulationKind::twin;
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> powder_id;
  std::optional<std::int64_t> container_id;
  std::string series_name;                   ///< sweep name; empty for twins
  std::string content_hash;                  ///< simulation_content_hash(); empty: not reusable
  std::string scene_text;
  std::string code_version;
  std::int64_t seed = 0;
  int threads = 1;
  double dt_s = 0.0;
  double wall_s = 0.0;
  std::string physics_json = "{}";           ///< terms active / skipped and why (JSON)
  std::string status = "complete";           ///< complete | failed | aborted
  std::int64_t particle_count = 0;
  std::string output_dir;                    ///< VTK, series.csv, dump (relative to the db's folder)
  std::string created_at;                    ///< set by insert_simulation when empty
  std::vector<SimulationAxisMotion> motion;
  std::vector<SimulationResult> results;
  std::vector<SimulationSeries> series;

  /// The value of a result key, std::nullopt if absent or not measurable.
  [[nodiscard]] std::optional<double> result(std::string_view key) const;
};

/// FNV-1a 64 of the parts joined by '\n', as 16 hex digits. Stable across machines.
[[nodiscard]] std::string content_hash(std::initializer_list<std::string_view> parts);
/// FNV-1a 64 of a file's bytes (16 hex digits); throws InputError(path) if it cannot be read.
[[nodiscard]] std::string file_content_hash(const std::filesystem::path& path);

/// Validates (finite dt > 0, threads >= 1, series of equal length, known experiment/powder/
/// container, axes x/y/z once each) and inserts the record, its motion, results and series in one
/// transaction; returns the new id. A record whose content_hash is already stored is not
/// inserted again: the existing id is returned (a second process finished the same run first).
/// Throws InputError naming the field; nothing is written then.
std::int64_t insert_simulation(Connection& db, const SimulationRecord& record);

/// The id of the stored simulation with this content hash.
[[nodiscard]] std::optional<std::int64_t> find_simulation_by_hash(Connection& db, std::string_view hash);
/// Throws InputError("--simulation", "simulation 42 not found").
[[nodiscard]] SimulationRecord get_simulation(Connection& db, std::int64_t id, bool with_series = true);

struct SimulationFilter {
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> powder_id;
  std::optional<std::int64_t> container_id;
  std::optional<SimulationKind> kind;
  std::optional<std::string> series_name;
};
/// Matching simulations by id ascending, with motion and results but without series.
[[nodiscard]] std::vector<SimulationRecord> list_simulations(Connection& db, const SimulationFilter& filter = {});

/// A settled bed: the checkpoint every vibration run of one powder in one (scaled) container
/// starts from. `scene_hash` identifies the settle scene (+ code version).
struct SettledBed {
  std::int64_t id = 0;
  std::string scene_hash;
  std::optional<std::int64_t> powder_id, container_id, simulation_id;
  std::string checkpoint_path;  ///< as given (relative to the db's folder)
  std::string checkpoint_hash;  ///< file_content_hash of the checkpoint
  std::int64_t checkpoint_bytes = 0;
  std::int64_t particle_count = 0;
  std::string created_at;
};
[[nodiscard]] std::optional<SettledBed> find_settled_bed(Connection& db, std::string_view scene_hash);
/// Inserts or replaces (same scene_hash) the bed record, in one transaction; returns its id.
std::int64_t put_settled_bed(Connection& db, const SettledBed& bed);

/// CSV of the simulations (one row per run: id, kind, experiment, motion per axis, every result
/// key as a column; keys name their unit, e.g. bed_height_m); all if `ids` is empty.
void export_simulations_csv(Connection& db, std::ostream& out, const std::vector<std::int64_t>& ids = {});
/// CSV of one simulation's time series: t_s and one column per series name (empty cell = none).
void export_simulation_series_csv(Connection& db, std::int64_t id, std::ostream& out);

}  // namespace rigtwin::db
