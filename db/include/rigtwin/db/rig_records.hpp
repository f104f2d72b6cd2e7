#pragma once
// A rig's records (issue 18): its motor nameplates, its eccentric calibrations with their dates
// and history, and its displacement sensors' records (model, serial, gain, offset, unit, date).
// History is never rewritten: a new eccentric calibration or sensor record is a new row, and an
// older one stays for the data taken while it was in force. Bad input throws rigtwin::InputError
// naming the field ("rig", "axis", "points", "calibrated_on", "channel", "unit", ...) and writes
// nothing. Values SI (amplitude_m, offset_m).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/model/eccentric.hpp"

namespace rigtwin::db {

// ---- rigs and motors ------------------------------------------------------------------------
/// Every rig, by id.
[[nodiscard]] std::vector<Rig> list_rigs(Connection& db);
/// The rig named `name_or_id`, or InputError("rig", "rig 'x' not found (known: ...)").
[[nodiscard]] Rig require_rig(Connection& db, const std::string& name_or_id);
/// Sets (or replaces) the nameplate of the rig's motor on `motor.axis`.
void set_rig_motor(Connection& db, const std::string& rig, const RigMotor& motor);

// ---- eccentric calibrations -----------------------------------------------------------------
struct EccentricAxisPoint {
  double setting = 0.0;            ///< eccentric-block setting (the rig's own scale)
  double amplitude_m = 0.0;        ///< amplitude measured at that setting (m)
  double reference_load_kg = 0.0;  ///< load on the table when it was measured (kg)
};

/// One dated calibration of one axis: its points, sorted by setting.
struct EccentricCalibrationRecord {
  std::int64_t id = 0;
  std::int64_t rig_id = 0;
  char axis = 'x';
  std::optional<std::string> calibrated_on;  ///< YYYY-MM-DD; none: undated (valid from the start)
  std::string note;
  std::string created_at;                    ///< when it was entered (UTC ISO-8601)
  std::vector<EccentricAxisPoint> points;

  /// The points as a model table for this axis (the other axes' columns are zero: only
  /// amplitude_m(setting, axis) of this record's axis is meaningful).
  [[nodiscard]] model::EccentricCalibration table() const;
};

struct EccentricCalibrationInput {
  std::string rig;  ///< name or id
  char axis = 'x';
  std::string calibrated_on;  ///< YYYY-MM-DD (required)
  std::string note;
  std::vector<EccentricAxisPoint> points;  ///< distinct settings, amplitudes >= 0
};

/// Adds a calibration; older ones stay. Returns its id.
std::int64_t add_eccentric_calibration(Connection& db, const EccentricCalibrationInput& input);
/// All of a rig's calibrations (history), by axis, then date (undated first), then id.
[[nodiscard]] std::vector<EccentricCalibrationRecord> list_eccentric_calibrations(Connection& db, std::int64_t rig_id);
/// The calibration of `axis` valid at `when` (a date or an ISO-8601 timestamp; its date part is
/// compared): the newest dated on or before it, the newest entered among those of that date; an
/// undated one only where no dated one is valid. std::nullopt where none.
[[nodiscard]] std::optional<EccentricCalibrationRecord> eccentric_calibration_at(Connection& db, std::int64_t rig_id,
                                                                               char axis, const std::string& when);
/// The newest calibration of each axis (what a new experiment would use), as Rig::calibration's
/// points (undated rows too).
[[nodiscard]] std::vector<CalibrationPoint> current_calibration_points(Connection& db, std::int64_t rig_id);

// ---- sensor records -------------------------------------------------------------------------
/// A displacement sensor's calibration record: calibrated = gain * raw + offset.
struct SensorRecord {
  std::int64_t id = 0;
  std::int64_t rig_id = 0;
  std::string rig_name;
  std::string channel;        ///< "top.x" (daq::parse_channel)
  std::string model, serial;
  double gain = 1.0;          ///< dimensionless
  double offset_m = 0.0;      ///< added after the gain, in the channel's stored SI unit (m for displacement; the name is the first kind's)
  std::string unit;           ///< the channel's unit as the lab states it ("mm")
  std::string calibrated_on;  ///< YYYY-MM-DD
  std::string note;
  std::string created_at;
  bool current = false;       ///< the newest record of its rig and channel
};

struct SensorRecordInput {
  std::string rig;  ///< name or id
  std::string channel, model, serial;
  double gain = 1.0;
  double offset_m = 0.0;
  std::string unit;  ///< required; "mm" for the displacement channels
  std::string calibrated_on;
  std::string note;
};

/// Adds a record; a previous record of the same rig and channel is superseded (kept as history).
std::int64_t add_sensor_record(Connection& db, const SensorRecordInput& input);
/// Every record (history included), of one rig or all, by rig, channel, id.
[[nodiscard]] std::vector<SensorRecord> list_sensor_records(Connection& db, std::optional<std::int64_t> rig_id = {});
/// The records in force on a rig, one per channel, by channel.
[[nodiscard]] std::vector<SensorRecord> current_sensor_records(Connection& db, std::int64_t rig_id);

/// Throws InputError(field, ...) unless `text` is a calendar date YYYY-MM-DD.
void require_iso_date(const std::string& text, const std::string& field);

}  // namespace rigtwin::db
