#pragma once
// The experiment store (issue 2): rigs with their motors and eccentric calibration, powders,
// containers and packing experiments with their bed heights before and after vibration and the
// Eq. 8 densities derived from them (rigtwin::model::packing_density, computed at insert time in
// the same transaction). All values SI; bad input throws rigtwin::InputError naming the field and
// writes nothing.
#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/model/density.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::db {

struct RigMotor {
  char axis = 'x';                 ///< 'x', 'y' or 'z'
  double rated_speed_rpm = 0.0;    ///< N_e, nameplate speed (r/min)
  double rated_frequency_hz = 0.0; ///< f_e, nameplate supply frequency (Hz)
  std::string note;
};

struct CalibrationPoint {
  char axis = 'x';
  double setting = 0.0;            ///< eccentric-block setting (rig's own scale)
  double amplitude_m = 0.0;        ///< vibration amplitude at that setting (m)
  double reference_load_kg = 0.0;  ///< load on the table when it was measured (kg)
};

struct Rig {
  std::int64_t id = 0;
  std::string name;
  int protocol_height_count = 10;  ///< bed heights to read per phase (paper: 10)
  int table_count = 3;
  std::string note;
  std::vector<RigMotor> motors;
  /// add_rig: undated points (one calibration per axis); find_rig: the newest calibration of each
  /// axis. Dated ones and their history: rig_records.hpp.
  std::vector<CalibrationPoint> calibration;
};

enum class PsdKind { mono, gaussian, lognormal, measured };
[[nodiscard]] std::string_view to_string(PsdKind kind) noexcept;
/// Throws InputError("--psd", ...) for an unknown kind.
[[nodiscard]] PsdKind psd_kind_from_string(std::string_view text);

struct Powder {
  std::int64_t id = 0;
  std::string name;
  std::string material_key;                     ///< model::material_catalogue() key, e.g. "316L"
  double particle_density_kg_m3 = 0.0;          ///< rho_p
  double particle_density_uncertainty_kg_m3 = 0.0;
  PsdKind psd_kind = PsdKind::mono;
  double psd_diameter_m = 0.0;                  ///< mono
  double psd_mean_m = 0.0, psd_std_m = 0.0;     ///< gaussian (Eq. 3-5)
  double psd_geometric_mean_m = 0.0, psd_geometric_std = 0.0;  ///< log-normal (Eq. 6-7)
  std::vector<double> psd_table_diameter_m;     ///< measured: sizes, increasing
  std::vector<double> psd_table_cumulative_percent;
  std::string note;
};

struct Container {
  std::int64_t id = 0;
  std::string name;
  double inner_diameter_m = 0.0;
  double height_m = 0.0;
  double diameter_tolerance_m = 0.0;  ///< +- half-width of the inner diameter's tolerance
  std::string note;
};

/// The table that carries the container: one of the rig's three (model::Table; its names are
/// model::to_string's).
using CarryingTable = model::Table;
[[nodiscard]] CarryingTable carrying_table_from_string(std::string_view text);  ///< InputError("--table")

/// What add_experiment needs. Rig, powder and container are referenced by name or by id
/// (a decimal string is tried as an id first).
struct ExperimentInput {
  std::string rig = "yang2020";
  std::string powder;
  std::string container;
  double powder_mass_kg = 0.0;
  double balance_resolution_kg = 1e-5;
  std::array<double, 3> inverter_frequency_hz{};  ///< x, y, z (0 = axis off)
  std::array<double, 3> eccentric_setting{};      ///< x, y, z
  double vibration_duration_s = 0.0;
  CarryingTable table = CarryingTable::top;
  std::string operator_name;
  std::string note;
  /// When the experiment was done, stored as its created_at: UTC ISO 8601 as utc_now_iso8601()
  /// writes it (db::normalize_utc_time reads a sheet's forms). Empty: now.
  std::string performed_at;
  std::vector<double> heights_before_m;  ///< bed heights round the rim before vibration
  std::vector<double> heights_after_m;   ///< and after; may be empty (not measured yet)
};

struct PhaseDensity {
  std::string phase;  ///< "before" / "after"
  std::vector<double> heights_m;
  model::DensityResult density;
};

struct Experiment {
  std::int64_t id = 0;
  std::string rig_name, powder_name, container_name;
  std::int64_t rig_id = 0, powder_id = 0, container_id = 0;
  double powder_mass_kg = 0.0;
  double balance_resolution_kg = 0.0;
  double particle_density_kg_m3 = 0.0;
  double container_diameter_m = 0.0;
  std::array<double, 3> inverter_frequency_hz{};
  std::array<double, 3> eccentric_setting{};
  double vibration_duration_s = 0.0;
  CarryingTable table = CarryingTable::top;
  std::string operator_name, note, created_at;
  std::vector<PhaseDensity> phases;  ///< "before" first, then "after" if measured
};

// ---- rigs ---------------------------------------------------------------------------------
/// Inserts a rig with its motors and calibration (one transaction); returns its id.
std::int64_t add_rig(Connection& db, const Rig& rig);
/// By name (or decimal id); std::nullopt if absent.
[[nodiscard]] std::optional<Rig> find_rig(Connection& db, const std::string& name_or_id);
/// Seeds the seed paper's rig "yang2020" if absent and returns its id: three tables; X and Y
/// motors 2880 r/min at 50 Hz (an ASSUMED nameplate: the paper gives Eq. 2 and a 50 Hz supply
/// but no motor data; 2880 r/min is the usual 2-pole induction nameplate); Z the same; protocol
/// 10 heights (paper Section 2.4); no eccentric calibration (the paper publishes none).
std::int64_t ensure_default_rig(Connection& db);

// ---- powders and containers ---------------------------------------------------------------
std::int64_t add_powder(Connection& db, const Powder& powder);
[[nodiscard]] std::optional<Powder> find_powder(Connection& db, const std::string& name_or_id);
[[nodiscard]] std::vector<Powder> list_powders(Connection& db);
std::int64_t add_container(Connection& db, const Container& container);
[[nodiscard]] std::optional<Container> find_container(Connection& db, const std::string& name_or_id);
[[nodiscard]] std::vector<Container> list_containers(Connection& db);

// ---- experiments --------------------------------------------------------------------------
/// Validates, computes Eq. 8 for each measured phase and inserts the experiment, its heights and
/// densities in one transaction: on any error nothing is written. Field names in errors follow
/// the CLI flags ("--mass-g" is reported as "powder_mass_kg"; the CLI maps them).
std::int64_t add_experiment(Connection& db, const ExperimentInput& input);
[[nodiscard]] std::vector<Experiment> list_experiments(Connection& db);
/// Throws InputError("experiment", "experiment 42 not found") for an unknown id.
[[nodiscard]] Experiment get_experiment(Connection& db, std::int64_t id);
/// Reads a time as labs write it — "2026-12-14", "2026-12-14 09:30", "2026-12-14T09:30:05.250Z",
/// "2026-12-14T10:30:05+01:00" (no offset: UTC) — and returns it in utc_now_iso8601()'s form
/// ("2026-12-14T09:30:05.250Z"). Throws InputError(field, ...) naming the expected forms.
[[nodiscard]] std::string normalize_utc_time(std::string_view text, const std::string& field);
/// The input that stores stored experiment `e` again (names, values, heights, its time): what an
/// edit starts from.
[[nodiscard]] ExperimentInput input_of(const Experiment& e);
/// CSV, one row per experiment and phase, SI units in the header; every experiment if `ids` empty.
void export_experiments_csv(Connection& db, std::ostream& out, const std::vector<std::int64_t>& ids = {});

}  // namespace rigtwin::db
