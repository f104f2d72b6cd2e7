// A rig's motors, dated eccentric calibrations and sensor records (see rig_records.hpp).
#include "rigtwin/db/rig_records.hpp"

#include <algorithm>
#include <chrono>
#include <set>

#include "eccentric_store.hpp"
#include "rigtwin/db/schema.hpp"
#include "validate.hpp"

namespace rigtwin::db {

using detail::fmt_num;

namespace {

void require_axis(char axis, const std::string& field) {
  if (axis != 'x' && axis != 'y' && axis != 'z')
    throw InputError(field, std::string("expected axis x, y or z, got '") + axis + "'");
}

std::string rig_names(Connection& db) { return detail::known_names(db, "rigs", "none yet; see `rigtwin rig add`"); }

std::vector<EccentricAxisPoint> read_points(Connection& db, std::int64_t calibration_id) {
  Statement st = db.prepare(
      "SELECT setting, amplitude_m, reference_load_kg FROM eccentric_calibration_points WHERE calibration_id = ? "
      "ORDER BY setting");
  st.bind(1, calibration_id);
  std::vector<EccentricAxisPoint> out;
  while (st.step()) out.push_back({st.column_double(0), st.column_double(1), st.column_double(2)});
  return out;
}

EccentricCalibrationRecord read_calibration_row(Connection& db, const Statement& st) {
  EccentricCalibrationRecord r;
  r.id = st.column_int64(0);
  r.rig_id = st.column_int64(1);
  r.axis = st.column_text(2).at(0);
  if (!st.is_null(3)) r.calibrated_on = st.column_text(3);
  r.note = st.column_text(4);
  r.created_at = st.column_text(5);
  r.points = read_points(db, r.id);
  return r;
}

SensorRecord read_sensor_row(const Statement& st) {
  SensorRecord s;
  s.id = st.column_int64(0);
  s.rig_id = st.column_int64(1);
  s.rig_name = st.column_text(2);
  s.channel = st.column_text(3);
  s.model = st.column_text(4);
  s.serial = st.column_text(5);
  s.gain = st.column_double(6);
  s.offset_m = st.column_double(7);
  s.unit = st.column_text(8);
  s.calibrated_on = st.column_text(9);
  s.note = st.column_text(10);
  s.created_at = st.column_text(11);
  s.current = st.column_int64(12) != 0;
  return s;
}

}  // namespace

void require_iso_date(const std::string& text, const std::string& field) {
  const auto bad = [&] { return InputError(field, "expected a date YYYY-MM-DD, got '" + text + "'"); };
  if (text.size() != 10 || text[4] != '-' || text[7] != '-') throw bad();
  for (std::size_t i : {0u, 1u, 2u, 3u, 5u, 6u, 8u, 9u})
    if (text[i] < '0' || text[i] > '9') throw bad();
  const std::chrono::year_month_day d{std::chrono::year{std::stoi(text.substr(0, 4))},
                                      std::chrono::month{static_cast<unsigned>(std::stoi(text.substr(5, 2)))},
                                      std::chrono::day{static_cast<unsigned>(std::stoi(text.substr(8, 2)))}};
  if (!d.ok()) throw InputError(field, "'" + text + "' is not a calendar date");
}

// ---- rigs and motors ------------------------------------------------------------------------
std::vector<Rig> list_rigs(Connection& db) {
  std::vector<std::int64_t> ids;
  Statement st = db.prepare("SELECT id FROM rigs ORDER BY id");
  while (st.step()) ids.push_back(st.column_int64(0));
  std::vector<Rig> out;
  for (const auto id : ids) out.push_back(*find_rig(db, std::to_string(id)));
  return out;
}

Rig require_rig(Connection& db, const std::string& name_or_id) {
  if (name_or_id.empty()) throw InputError("rig", "required: a rig name or id (known: " + rig_names(db) + ")");
  auto rig = find_rig(db, name_or_id);
  if (!rig) throw InputError("rig", "rig '" + name_or_id + "' not found (known: " + rig_names(db) + ")");
  return *rig;
}

void set_rig_motor(Connection& db, const std::string& rig_name, const RigMotor& motor) {
  require_axis(motor.axis, "axis");
  detail::require_positive(motor.rated_speed_rpm, "rated_speed_rpm");
  detail::require_positive(motor.rated_frequency_hz, "rated_frequency_hz");
  Transaction tx(db);
  const Rig rig = require_rig(db, rig_name);
  Statement st = db.prepare(
      "INSERT INTO rig_motors (rig_id, axis, rated_speed_rpm, rated_frequency_hz, note) VALUES (?, ?, ?, ?, ?) "
      "ON CONFLICT (rig_id, axis) DO UPDATE SET rated_speed_rpm = excluded.rated_speed_rpm, "
      "rated_frequency_hz = excluded.rated_frequency_hz, note = excluded.note");
  st.bind(1, rig.id).bind(2, std::string(1, motor.axis)).bind(3, motor.rated_speed_rpm)
      .bind(4, motor.rated_frequency_hz).bind(5, motor.note);
  st.run();
  tx.commit();
}

// ---- eccentric calibrations -----------------------------------------------------------------
model::EccentricCalibration EccentricCalibrationRecord::table() const {
  std::vector<model::EccentricPoint> pts;
  const auto ax = static_cast<std::size_t>(axis - 'x');
  for (const auto& p : points) {
    model::EccentricPoint e{p.setting, {}};
    e.amplitude_m[ax] = p.amplitude_m;
    pts.push_back(e);
  }
  return model::EccentricCalibration(std::move(pts), points.empty() ? 0.0 : points.front().reference_load_kg);
}

std::int64_t detail::insert_eccentric_calibration(Connection& db, std::int64_t rig_id, char axis,
                                                  const std::optional<std::string>& calibrated_on,
                                                  const std::string& note, const std::vector<EccentricAxisPoint>& points) {
  Statement c = db.prepare(
      "INSERT INTO eccentric_calibrations (rig_id, axis, calibrated_on, note, created_at) VALUES (?, ?, ?, ?, ?)");
  c.bind(1, rig_id).bind(2, std::string(1, axis)).bind(3, calibrated_on).bind(4, note).bind(5, utc_now_iso8601());
  c.run();
  const std::int64_t id = db.last_insert_rowid();
  Statement p = db.prepare(
      "INSERT INTO eccentric_calibration_points (calibration_id, setting, amplitude_m, reference_load_kg) "
      "VALUES (?, ?, ?, ?)");
  for (const auto& pt : points) {
    p.bind(1, id).bind(2, pt.setting).bind(3, pt.amplitude_m).bind(4, pt.reference_load_kg);
    p.run();
  }
  return id;
}

std::int64_t add_eccentric_calibration(Connection& db, const EccentricCalibrationInput& in) {
  require_axis(in.axis, "axis");
  require_iso_date(in.calibrated_on, "calibrated_on");
  if (in.points.empty()) throw InputError("points", "expected at least one SETTING:AMPLITUDE_MM point, got none");
  std::set<double> settings;
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const std::string f = "points[" + std::to_string(i) + "]";
    detail::require_finite(in.points[i].setting, f);
    detail::require_non_negative(in.points[i].amplitude_m, f);
    detail::require_non_negative(in.points[i].reference_load_kg, "reference_load_kg");
    if (!settings.insert(in.points[i].setting).second)
      throw InputError(f, "setting " + fmt_num(in.points[i].setting) + " is given twice");
  }
  Transaction tx(db);
  const Rig rig = require_rig(db, in.rig);
  const std::int64_t id = detail::insert_eccentric_calibration(db, rig.id, in.axis, in.calibrated_on, in.note, in.points);
  tx.commit();
  return id;
}

std::vector<EccentricCalibrationRecord> list_eccentric_calibrations(Connection& db, std::int64_t rig_id) {
  Statement st = db.prepare(
      "SELECT id, rig_id, axis, calibrated_on, note, created_at FROM eccentric_calibrations "
      "WHERE rig_id = ? ORDER BY axis, coalesce(calibrated_on, ''), id");
  st.bind(1, rig_id);
  std::vector<EccentricCalibrationRecord> out;
  while (st.step()) out.push_back(read_calibration_row(db, st));
  return out;
}

std::optional<EccentricCalibrationRecord> eccentric_calibration_at(Connection& db, std::int64_t rig_id, char axis,
                                                                   const std::string& when) {
  require_axis(axis, "axis");
  // Undated (migrated) calibrations sort before every date: valid from the start, replaced by
  // the first dated one. The date part of a timestamp is its first ten characters.
  Statement st = db.prepare(
      "SELECT id, rig_id, axis, calibrated_on, note, created_at FROM eccentric_calibrations "
      "WHERE rig_id = ? AND axis = ? AND coalesce(calibrated_on, '') <= substr(?, 1, 10) "
      "ORDER BY coalesce(calibrated_on, '') DESC, id DESC LIMIT 1");
  st.bind(1, rig_id).bind(2, std::string(1, axis)).bind(3, when);
  if (!st.step()) return std::nullopt;
  return read_calibration_row(db, st);
}

std::vector<CalibrationPoint> current_calibration_points(Connection& db, std::int64_t rig_id) {
  // The newest calibration per axis: dated after undated, later date after earlier, then id.
  Statement st = db.prepare(
      "SELECT c.axis, p.setting, p.amplitude_m, p.reference_load_kg FROM eccentric_calibrations c "
      "JOIN eccentric_calibration_points p ON p.calibration_id = c.id "
      "WHERE c.rig_id = ? AND c.id = (SELECT d.id FROM eccentric_calibrations d WHERE d.rig_id = c.rig_id AND "
      "d.axis = c.axis ORDER BY coalesce(d.calibrated_on, '') DESC, d.id DESC LIMIT 1) "
      "ORDER BY c.axis, p.setting");
  st.bind(1, rig_id);
  std::vector<CalibrationPoint> out;
  while (st.step()) out.push_back({st.column_text(0).at(0), st.column_double(1), st.column_double(2), st.column_double(3)});
  return out;
}

// ---- sensor records -------------------------------------------------------------------------
std::int64_t add_sensor_record(Connection& db, const SensorRecordInput& in) {
  detail::require_name(in.channel, "channel");
  detail::require_name(in.model, "model");
  detail::require_name(in.serial, "serial");
  if (in.unit.empty()) throw InputError("unit", "required: the unit of the channel's calibrated values (mm)");
  detail::require_finite(in.gain, "gain");
  if (in.gain == 0.0) throw InputError("gain", "must not be 0 (calibrated = gain * raw + offset)");
  detail::require_finite(in.offset_m, "offset");
  require_iso_date(in.calibrated_on, "calibrated_on");
  Transaction tx(db);
  const Rig rig = require_rig(db, in.rig);
  Statement st = db.prepare(
      "INSERT INTO sensor_records (rig_id, channel, model, serial, gain, offset_m, unit, calibrated_on, note, "
      "created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, rig.id).bind(2, in.channel).bind(3, in.model).bind(4, in.serial).bind(5, in.gain).bind(6, in.offset_m)
      .bind(7, in.unit).bind(8, in.calibrated_on).bind(9, in.note).bind(10, utc_now_iso8601());
  st.run();
  const std::int64_t id = db.last_insert_rowid();
  tx.commit();
  return id;
}

std::vector<SensorRecord> list_sensor_records(Connection& db, std::optional<std::int64_t> rig_id) {
  // `current`: the newest record of its rig and channel (the view sensor_records_current).
  Statement st = db.prepare(
      "SELECT s.id, s.rig_id, r.name, s.channel, s.model, s.serial, s.gain, s.offset_m, s.unit, s.calibrated_on, "
      "s.note, s.created_at, s.id IN (SELECT c.id FROM sensor_records_current c) "
      "FROM sensor_records s JOIN rigs r ON r.id = s.rig_id "
      "WHERE ?1 IS NULL OR s.rig_id = ?1 ORDER BY s.rig_id, s.channel, s.id");
  st.bind(1, rig_id);
  std::vector<SensorRecord> out;
  while (st.step()) out.push_back(read_sensor_row(st));
  return out;
}

std::vector<SensorRecord> current_sensor_records(Connection& db, std::int64_t rig_id) {
  std::vector<SensorRecord> all = list_sensor_records(db, rig_id);
  std::erase_if(all, [](const SensorRecord& s) { return !s.current; });
  return all;
}

}  // namespace rigtwin::db
