#pragma once
// Flags shared by `twin run`, `sweep` and `demo` (the twin's size, length and time step), the
// twin library's error subjects as those flags, the stderr progress line with its estimate of
// time left, and the JSON of a stored run.
#include <CLI/CLI.hpp>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "db_cli.hpp"
#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/twin/context.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::app {

struct TwinCliArgs {
  std::string scene;               ///< --scene BASE
  std::int64_t particles = 800;
  double cycles = 30.0;
  std::string dt_s = "auto";       ///< --dt-s: seconds, or auto (the step rule, twin/scene.hpp)
  double max_vibration_s = 4.0;
  double settle_window_cycles = 6.0;
  double settle_tolerance = 1.0;
  std::uint64_t seed = 12345;
  std::string drive = "sine";      ///< --drive sine|series (`twin run` only: a sweep has no trace)
  std::string container_correction = "wall-layer";  ///< --container-correction none|wall-layer (`twin run`)
};

void add_twin_size_options(CLI::App* cmd, TwinCliArgs& args);
/// --drive sine|series: the fitted sine of each moving axis or its measured displacement
/// (twin/drive.hpp).
void add_twin_drive_option(CLI::App* cmd, TwinCliArgs& args);
/// Validates the flags and loads --scene BASE (InputError("--scene", ...) when it cannot be used).
[[nodiscard]] twin::TwinOptions make_twin_options(const TwinCliArgs& args);
/// The database's folder, this executable's code version, `threads` per DEM run.
[[nodiscard]] twin::TwinContext make_twin_context(const std::string& db_file, int threads);
/// The twin library's error subjects (twin/error.hpp) as the flags of `twin run` and `sweep`.
[[nodiscard]] FlagNames twin_flag_names();

/// Rate-limited progress on stderr (spdlog info): "<what>: 42 % ... ~12 s left".
class ProgressLine {
 public:
  explicit ProgressLine(std::string what, double every_s = 2.0) : mWhat(std::move(what)), mEvery(every_s) {}
  /// fraction in [0, 1] of the work, elapsed wall seconds since it started.
  void update(double fraction, double elapsed_s, const std::string& detail = {});

 private:
  std::string mWhat;
  double mEvery;
  double mLast = -1e9;
  std::mutex mMutex;
};

/// {"simulation_id", "reused", "kind", "particles", "wall_s", "dt_s", results with units in
/// the keys, motion per axis (amplitude_mm, frequency_hz, phase_rad), "output_dir"}.
[[nodiscard]] nlohmann::json simulation_json(const db::SimulationRecord& record, bool reused);
/// {"prediction_id", "reused", "packing_density_bulk_eq8", "packing_density_bulk_eq8_u",
/// "u_replicas", "u_extrapolation", "raw_packing_density_bulk_eq8", "correction",
/// "extrapolated_to_s", "law", "replicas", "converged", "particles", "replica_values" [...]}.
[[nodiscard]] nlohmann::json prediction_json(const db::PredictionRecord& record, bool reused);
/// --axes "xz" as the distinct axis letters in order; InputError("--axes", ...) for other letters
/// or none.
[[nodiscard]] std::string parse_axes(const std::string& text);
/// The --powder and --container of a command, by name or id; InputError naming the flag and where
/// to look when one is not stored.
[[nodiscard]] std::pair<db::Powder, db::Container> find_powder_and_container(db::Connection& conn,
                                                                           const std::string& powder,
                                                                           const std::string& container);

/// --calibration active|none|ID (`twin run`, `sweep`, `optimize`): which contact parameters.
void add_calibration_option(CLI::App* cmd, std::string& choice);
/// Puts the chosen calibration's posterior means into o.contact (and its id into
/// o.calibration_id); returns the line that says which calibration was used, empty for none.
/// Throws InputError("--calibration", ...) for a bad choice or another powder's calibration.
std::string apply_calibration(db::Connection& conn, const db::Powder& powder, const std::string& choice,
                              twin::TwinOptions& o);
/// One text line per result.
[[nodiscard]] std::string simulation_text(const db::SimulationRecord& record, bool reused);

}  // namespace rigtwin::app
