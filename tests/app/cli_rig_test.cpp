// `rigtwin rig|sensor` and `daq record --rig` end to end (issue 18), the real binary on a real
// file: rigs with motors, dated eccentric calibrations and sensor records; an experiment's
// amplitude from the calibration valid at its date; sensor records applied while recording and
// stored with the run, so a recalibration never rewrites an old run; bad input refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "run_cli.hpp"

namespace rig_cli_test {

using rigtwin::test::CliResult;
using rigtwin::test::run_cli;
using rigtwin::test::TempDir;
using rigtwin::test::with;

std::string shown(const CliResult& r) { return "exit " + std::to_string(r.exit_code) + "\nout: " + r.out + "\nerr: " + r.err; }

const std::string cLog = std::string(RIGTWIN_SOURCE_DIR) + "/examples/logs/virtual-30hz.csv";

struct RigLab {
  TempDir dir;
  std::string db = (dir.path / "lab.db").string();

  CliResult ok(std::vector<std::string> args) const {
    args.push_back("--db");
    args.push_back(db);
    auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 0) << shown(r);
    return r;
  }
  nlohmann::json json(std::vector<std::string> args) const {
    args.push_back("--json");
    const auto r = ok(args);
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }
  /// Rows in the tables any of these commands writes.
  std::int64_t stored_rows() const {
    rigtwin::db::Connection c(db, rigtwin::db::OpenMode::read_only);
    auto st = c.prepare(
        "SELECT (SELECT count(*) FROM rigs) + (SELECT count(*) FROM rig_motors) + "
        "(SELECT count(*) FROM eccentric_calibrations) + (SELECT count(*) FROM eccentric_calibration_points) + "
        "(SELECT count(*) FROM sensor_records) + (SELECT count(*) FROM sensor_runs) + "
        "(SELECT count(*) FROM sensor_samples)");
    st.step();
    return st.column_int64(0);
  }
  rigtwin::db::SensorRunData run(std::int64_t id) const {
    rigtwin::db::Connection c(db, rigtwin::db::OpenMode::read_only);
    return rigtwin::db::load_sensor_run(c, id);
  }
  std::vector<std::string> sensor_x(const std::string& gain, const std::string& offset_mm, const std::string& date) const {
    return {"sensor", "add", "--rig", "lab", "--channel", "top.x", "--model", "LK-G5001", "--serial", "SN-7",
            "--gain", gain, "--offset-mm", offset_mm, "--unit", "mm", "--calibrated-on", date};
  }
  std::vector<std::string> replay(const std::string& log) const {
    return {"daq", "record", "--source", "replay:" + log + "?speed=max", "--quiet"};
  }
};

/// The records stored with a run (its metadata's sensor_calibration, a JSON array as a string).
nlohmann::json stored_records(const rigtwin::db::SensorRunData& run) {
  const auto meta = nlohmann::json::parse(run.info.metadata_json);
  return meta.contains("sensor_calibration") ? nlohmann::json::parse(meta.at("sensor_calibration").get<std::string>())
                                             : nlohmann::json();
}

TEST(CliRig, AddListShowWithMotorsCalibrationHistoryAndSensors) {
  RigLab t;
  const auto added = t.json({"rig", "add", "--name", "lab", "--tables", "2", "--heights-per-phase", "8", "--note", "bench B"});
  EXPECT_EQ(added.at("name"), "lab");
  EXPECT_EQ(added.at("table_count"), 2);
  EXPECT_EQ(added.at("heights_per_phase"), 8);
  t.ok({"rig", "set-motor", "--rig", "lab", "--axis", "x", "--rated-speed-rpm", "1440", "--rated-frequency-hz", "50"});
  t.ok({"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0,100:1", "--date", "2020-01-01"});
  const auto second = t.json({"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0,50:0.9,100:2",
                              "--reference-load-kg", "2.5", "--date", "2022-01-01", "--note", "after bearing change"});
  EXPECT_EQ(second.at("calibrated_on"), "2022-01-01");
  EXPECT_EQ(second.at("points").size(), 3U);
  t.ok(t.sensor_x("1.01", "-0.02", "2025-01-10"));
  t.ok(t.sensor_x("0.99", "0.01", "2025-06-10"));

  const auto list = t.json({"rig", "list"});
  ASSERT_EQ(list.size(), 1U);
  EXPECT_EQ(list[0].at("motors").at(0).at("rated_speed_rpm"), 1440.0);

  const auto show = t.json({"rig", "show", "lab"});
  EXPECT_EQ(show.at("rig_id"), added.at("rig_id"));
  const auto& ecc = show.at("eccentric_calibration");
  ASSERT_EQ(ecc.at("current").size(), 1U);
  EXPECT_EQ(ecc.at("current")[0].at("calibrated_on"), "2022-01-01");
  EXPECT_DOUBLE_EQ(ecc.at("current")[0].at("points")[1].at("amplitude_mm").get<double>(), 0.9);
  EXPECT_EQ(ecc.at("current")[0].at("points")[1].at("reference_load_kg"), 2.5);
  ASSERT_EQ(ecc.at("history").size(), 2U);
  EXPECT_EQ(ecc.at("history")[0].at("calibrated_on"), "2020-01-01");
  EXPECT_DOUBLE_EQ(ecc.at("history")[0].at("points")[1].at("amplitude_mm").get<double>(), 1.0);
  const auto& sensors = show.at("sensors");
  ASSERT_EQ(sensors.at("current").size(), 1U);
  EXPECT_EQ(sensors.at("current")[0].at("gain"), 0.99);
  EXPECT_EQ(sensors.at("current")[0].at("unit"), "mm");
  ASSERT_EQ(sensors.at("history").size(), 2U);
  EXPECT_FALSE(sensors.at("history")[0].at("current").get<bool>());
  EXPECT_DOUBLE_EQ(sensors.at("history")[0].at("offset_mm").get<double>(), -0.02);

  const auto by_id = t.json({"rig", "show", std::to_string(added.at("rig_id").get<int>())});
  EXPECT_EQ(by_id.at("name"), "lab");
  const auto sensor_list = t.json({"sensor", "list", "--rig", "lab"});
  EXPECT_EQ(sensor_list.size(), 2U);

  // `motor --rig --axis`: Eq. 2 from the stored nameplate, 1440 r/min at 50 Hz -> 864 r/min at 30 Hz.
  const auto m = t.json({"motor", "--rig", "lab", "--axis", "x", "--frequency-hz", "30"});
  EXPECT_DOUBLE_EQ(m.at("speed_rpm").get<double>(), 864.0);
  EXPECT_DOUBLE_EQ(m.at("rated_speed_rpm").get<double>(), 1440.0);
}

TEST(CliRig, AnExperimentsAmplitudeComesFromTheCalibrationValidAtItsDate) {
  RigLab t;
  t.ok({"rig", "add", "--name", "lab"});
  t.ok({"rig", "set-motor", "--rig", "lab", "--axis", "x", "--rated-speed-rpm", "2880", "--rated-frequency-hz", "50"});
  t.ok({"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0,100:1", "--date", "2020-01-01"});
  t.ok({"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0,100:2", "--date", "2022-01-01"});
  t.ok({"powder", "add", "--name", "steel", "--material", "316L", "--psd", "mono", "--diameter-um", "300"});
  t.ok({"container", "add", "--name", "c30", "--diameter-mm", "30", "--height-mm", "100"});
  const std::vector<std::string> exp = {"experiment", "add", "--rig", "lab", "--powder", "steel", "--container", "c30",
                                        "--mass-g", "100", "--heights-before-mm", "30,30,30,30,30,30,30,30,30,30",
                                        "--inverter-hz-x", "40", "--eccentric-x", "50", "--duration-s", "30"};
  t.ok(exp);
  t.ok(exp);
  {
    // Experiment 1 was made in mid-2021 (between the two calibrations); experiment 2 today.
    rigtwin::db::Connection c(t.db);
    c.exec("UPDATE experiments SET created_at = '2021-06-01T12:00:00.000Z' WHERE id = 1");
  }
  const std::string source = "virtual:?channels=top.x&fx=40&ax_mm=0.6&noise_mm=0.001&rate_hz=4000&duration_s=2";
  t.ok({"daq", "record", "--experiment", "1", "--quiet", "--source", source});
  t.ok({"daq", "record", "--experiment", "2", "--quiet", "--source", source});
  const auto a1 = t.json({"daq", "analyze", "--run", "1"});
  const auto a2 = t.json({"daq", "analyze", "--run", "2"});
  // Setting 50: 0.5 mm in the 2020 calibration, 1 mm in the 2022 one.
  EXPECT_NEAR(a1.at("channels")[0].at("eccentric").at("predicted_amplitude_mm").get<double>(), 0.5, 1e-12) << a1.dump();
  EXPECT_NEAR(a2.at("channels")[0].at("eccentric").at("predicted_amplitude_mm").get<double>(), 1.0, 1e-12) << a2.dump();
}

TEST(CliRig, DaqRecordWithRigAppliesTheSensorRecordsAndARecalibrationLeavesOldRunsAlone) {
  RigLab t;
  t.ok({"rig", "add", "--name", "lab"});
  t.ok(t.replay(cLog));  // run 1: raw
  t.ok(t.sensor_x("1.25", "0.1", "2025-01-10"));
  const std::string copy = (t.dir.path / "calibrated.csv").string();
  t.ok(with(t.replay(cLog), {"--rig", "lab", "--log-out", copy}));  // run 2
  const auto raw = t.run(1);
  const auto cal = t.run(2);
  ASSERT_EQ(raw.ticks, cal.ticks);
  ASSERT_EQ(raw.info.channels, cal.info.channels);
  const std::size_t w = raw.info.channels.size();
  const std::size_t x = static_cast<std::size_t>(
      std::find(raw.info.channels.begin(), raw.info.channels.end(), "top.x") - raw.info.channels.begin());
  ASSERT_LT(x, w);
  const auto records = stored_records(cal);
  ASSERT_EQ(records.size(), 1U) << cal.info.metadata_json;
  EXPECT_EQ(records[0].at("channel"), "top.x");
  EXPECT_EQ(records[0].at("serial"), "SN-7");
  EXPECT_EQ(records[0].at("calibrated_on"), "2025-01-10");
  EXPECT_EQ(records[0].at("unit"), "mm");
  const double gain = records[0].at("gain").get<double>();
  const double offset_m = records[0].at("offset_m").get<double>();
  EXPECT_EQ(gain, 1.25);
  EXPECT_EQ(offset_m, 0.1 * 1e-3);
  std::size_t compared = 0;
  for (std::size_t r = 0; r < raw.ticks.size(); ++r) {
    for (std::size_t c = 0; c < w; ++c) {
      const double v = raw.values_m[r * w + c];
      const double expected = c == x ? gain * v + offset_m : v;
      ASSERT_EQ(cal.values_m[r * w + c], expected) << "row " << r << " channel " << raw.info.channels[c];
      ++compared;
    }
  }
  EXPECT_GT(compared, 5000U);
  EXPECT_TRUE(stored_records(raw).is_null());  // without --rig nothing changes

  // Recalibrate: a new run uses the new record; the old run keeps its values and records.
  t.ok(t.sensor_x("2", "0", "2025-06-10"));
  t.ok(with(t.replay(cLog), {"--rig", "lab"}));  // run 3
  const auto again = t.run(2);
  EXPECT_EQ(again.values_m, cal.values_m);
  EXPECT_EQ(again.info.metadata_json, cal.info.metadata_json);
  const auto recal = t.run(3);
  EXPECT_EQ(stored_records(recal)[0].at("gain"), 2.0);
  EXPECT_EQ(recal.values_m[x], 2.0 * raw.values_m[x]);

  // A log of calibrated values (its metadata says so) is not calibrated twice: refused with
  // --rig, recorded unchanged without.
  const auto before = t.stored_rows();
  const auto twice = run_cli(with(t.replay(copy), {"--rig", "lab", "--db", t.db}));
  EXPECT_EQ(twice.exit_code, 2) << shown(twice);
  EXPECT_NE(twice.err.find("--rig"), std::string::npos) << twice.err;
  EXPECT_NE(twice.err.find("sensor_calibration"), std::string::npos) << twice.err;
  EXPECT_EQ(std::count(twice.err.begin(), twice.err.end(), '\n'), 1) << twice.err;
  EXPECT_EQ(t.stored_rows(), before);
  t.ok(t.replay(copy));  // run 4
  const auto plain = t.run(4);
  ASSERT_EQ(plain.values_m.size(), cal.values_m.size());
  for (std::size_t i = 0; i < cal.values_m.size(); ++i) {
    // The CSV copy holds mm to the log format's precision: within a rounding of the stored value.
    ASSERT_NEAR(plain.values_m[i], cal.values_m[i], 1e-9) << i;
  }
  EXPECT_EQ(stored_records(plain).size(), 1U);  // the log's own record, carried along
}


TEST(CliRig, SensorRecordsOfTheOtherKindsTakeTheirChannelsUnitAndStoreTheOffsetInSi) {
  RigLab t;
  t.ok({"rig", "add", "--name", "lab"});
  const auto acc = t.json({"sensor", "add", "--rig", "lab", "--channel", "top.z.accel", "--model", "PCB 352C33",
                           "--serial", "A1", "--gain", "1.02", "--offset", "-0.05", "--unit", "m/s^2",
                           "--calibrated-on", "2025-03-01"});
  EXPECT_DOUBLE_EQ(acc["offset_m"].get<double>(), -0.05);  // m/s^2 is the stored unit
  const auto rh = t.json({"sensor", "add", "--rig", "lab", "--channel", "top.humidity", "--model", "SHT45", "--serial",
                          "H1", "--gain", "1", "--offset", "1.5", "--unit", "%", "--calibrated-on", "2025-03-01"});
  EXPECT_NEAR(rh["offset_m"].get<double>(), 0.015, 1e-15);  // +1.5 % RH as a fraction
}

struct RigBad {
  const char* name;
  const char* flag;  // named in the one-line error
  std::vector<std::string> args;
};

class CliRigBadInput : public ::testing::TestWithParam<RigBad> {};

TEST_P(CliRigBadInput, ExitsTwoWithOneLineNamingTheFlagAndStoresNothing) {
  RigLab t;
  t.ok({"rig", "add", "--name", "lab"});
  t.ok({"rig", "set-motor", "--rig", "lab", "--axis", "x", "--rated-speed-rpm", "2880", "--rated-frequency-hz", "50"});
  const auto before = t.stored_rows();
  std::vector<std::string> args = GetParam().args;
  for (auto& a : args)
    if (a == "LOG") a = "replay:" + cLog + "?speed=max";
  args.push_back("--db");
  args.push_back(t.db);
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << shown(r);
  EXPECT_NE(r.err.find(GetParam().flag), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(t.stored_rows(), before);
}

/// A good `sensor add` with `key`'s value replaced ("" drops the flag).
std::vector<std::string> sensor_with(const std::string& key, const std::string& value) {
  std::vector<std::string> a = {"sensor", "add", "--rig", "lab", "--channel", "top.x", "--model", "M", "--serial", "S",
                                "--gain", "1", "--offset-mm", "0", "--unit", "mm", "--calibrated-on", "2025-01-01"};
  const auto it = std::find(a.begin(), a.end(), key);
  if (value.empty()) {
    a.erase(it, it + 2);
  } else {
    *(it + 1) = value;
  }
  return a;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliRigBadInput,
    ::testing::Values(
        RigBad{"DuplicateRigName", "--name", {"rig", "add", "--name", "lab"}},
        RigBad{"TextTables", "--tables", {"rig", "add", "--name", "b", "--tables", "three"}},
        RigBad{"UnknownRigCalibration", "--rig",
               {"rig", "calibrate-eccentric", "--rig", "nope", "--axis", "x", "--points", "0:0,100:1"}},
        RigBad{"PointWithoutColon", "--points[1]",
               {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0,100"}},
        RigBad{"TextAmplitude", "--points[0]",
               {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:zero,100:1"}},
        RigBad{"RepeatedSetting", "--points[1]",
               {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "100:1,100:2"}},
        RigBad{"NoPoints", "--points", {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", ","}},
        RigBad{"BadDate", "--date",
               {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "x", "--points", "0:0", "--date", "2025-02-30"}},
        RigBad{"BadAxis", "--axis", {"rig", "calibrate-eccentric", "--rig", "lab", "--axis", "w", "--points", "0:0"}},
        RigBad{"MotorNegativeSpeed", "--rated-speed-rpm",
               {"rig", "set-motor", "--rig", "lab", "--axis", "y", "--rated-speed-rpm", "-5", "--rated-frequency-hz", "50"}},
        RigBad{"SensorWithoutUnit", "--unit", sensor_with("--unit", "")},
        RigBad{"SensorWrongUnit", "--unit", sensor_with("--unit", "V")},
        RigBad{"SensorUnknownChannel", "--channel", sensor_with("--channel", "roof.q")},
        RigBad{"AccelerometerInMillimetres", "--unit", sensor_with("--channel", "top.x.accel")},
        RigBad{"OffsetMmOnAHumidityChannel", "--offset-mm",
               {"sensor", "add", "--rig", "lab", "--channel", "top.humidity", "--model", "M", "--serial", "S", "--gain",
                "1", "--offset-mm", "0", "--unit", "percent", "--calibrated-on", "2025-01-01"}},
        RigBad{"SensorUnknownRig", "--rig", sensor_with("--rig", "other")},
        RigBad{"SensorTextGain", "--gain", sensor_with("--gain", "x2")},
        RigBad{"SensorZeroGain", "--gain", sensor_with("--gain", "0")},
        RigBad{"SensorBadDate", "--calibrated-on", sensor_with("--calibrated-on", "10.01.2025")},
        RigBad{"RecordUnknownRig", "--rig", {"daq", "record", "--source", "LOG", "--quiet", "--rig", "other"}},
        RigBad{"RecordRigWithoutSensors", "--rig", {"daq", "record", "--source", "LOG", "--quiet", "--rig", "lab"}},
        RigBad{"MotorAxisWithoutNameplate", "--axis", {"motor", "--rig", "lab", "--axis", "z", "--frequency-hz", "30"}},
        RigBad{"MotorRigAndNameplate", "--rated-speed-rpm",
               {"motor", "--rig", "lab", "--axis", "x", "--rated-speed-rpm", "2880", "--frequency-hz", "30"}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace rig_cli_test
