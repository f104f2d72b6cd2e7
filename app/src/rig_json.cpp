// JSON of a rig's records (see rig_json.hpp).
#include "rig_json.hpp"

#include "rigtwin/db/schema.hpp"

namespace rigtwin::app {

nlohmann::ordered_json motor_json(const db::RigMotor& m) {
  nlohmann::ordered_json j;
  j["axis"] = std::string(1, m.axis);
  j["rated_speed_rpm"] = m.rated_speed_rpm;
  j["rated_frequency_hz"] = m.rated_frequency_hz;
  j["note"] = m.note;
  return j;
}

nlohmann::ordered_json eccentric_calibration_json(const db::EccentricCalibrationRecord& c) {
  nlohmann::ordered_json j;
  j["calibration_id"] = c.id;
  j["axis"] = std::string(1, c.axis);
  // null: an undated calibration (from a file made before calibrations had dates).
  j["calibrated_on"] = c.calibrated_on ? nlohmann::ordered_json(*c.calibrated_on) : nlohmann::ordered_json(nullptr);
  j["note"] = c.note;
  j["created_at"] = c.created_at;
  nlohmann::ordered_json pts = nlohmann::ordered_json::array();
  for (const auto& p : c.points) {
    pts.push_back({{"setting", p.setting}, {"amplitude_mm", p.amplitude_m * 1e3}, {"reference_load_kg", p.reference_load_kg}});
  }
  j["points"] = std::move(pts);
  return j;
}

nlohmann::ordered_json sensor_record_json(const db::SensorRecord& s) {
  nlohmann::ordered_json j;
  j["sensor_record_id"] = s.id;
  j["rig"] = s.rig_name;
  j["channel"] = s.channel;
  j["model"] = s.model;
  j["serial"] = s.serial;
  j["gain"] = s.gain;
  j["offset_mm"] = s.offset_m * 1e3;
  j["offset_m"] = s.offset_m;  // the value applied, exactly (offset_mm is rounded through * 1e3)
  j["unit"] = s.unit;
  j["calibrated_on"] = s.calibrated_on;
  j["note"] = s.note;
  j["created_at"] = s.created_at;
  j["current"] = s.current;
  return j;
}

std::string utc_today() { return db::utc_now_iso8601().substr(0, 10); }

}  // namespace rigtwin::app
