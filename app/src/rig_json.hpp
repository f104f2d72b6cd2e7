#pragma once
// JSON of a rig's records (rig show, sensor list, the sensor records stored with a recorded
// run): units in every key (amplitude_mm, offset_mm and offset_m, rated_speed_rpm).
#include <nlohmann/json.hpp>

#include "rigtwin/db/rig_records.hpp"

namespace rigtwin::app {

[[nodiscard]] nlohmann::ordered_json motor_json(const db::RigMotor& m);
[[nodiscard]] nlohmann::ordered_json eccentric_calibration_json(const db::EccentricCalibrationRecord& c);
/// Also what `daq record --rig` stores per applied record under the run's `sensor_calibration`.
[[nodiscard]] nlohmann::ordered_json sensor_record_json(const db::SensorRecord& s);

/// Today's date (UTC), YYYY-MM-DD: the default calibration date.
[[nodiscard]] std::string utc_today();

}  // namespace rigtwin::app
