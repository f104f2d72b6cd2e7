// `rigtwin sensor add|list` (issue 18): the displacement sensors' calibration records of a rig
// (model, serial, gain, offset, unit, date). `daq record --rig` applies the records in force
// (calibrated = gain * raw + offset) and stores them with the run; a newer record for a channel
// supersedes the older one, which stays for the runs recorded under it.
#include <fmt/format.h>

#include <iostream>
#include <cmath>
#include <memory>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rig_json.hpp"
#include "rigtwin/daq/channel.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

struct SensorArgs {
  std::string db = cDefaultDbFile;
  std::string rig, channel, model, serial, gain, offset_mm, offset, unit, calibrated_on, note;
  bool json = false;
};

const FlagNames cSensorFlags = {{"rig", "--rig"},     {"channel", "--channel"}, {"model", "--model"},
                                {"serial", "--serial"}, {"gain", "--gain"},     {"offset", "--offset-mm"},
                                {"unit", "--unit"},   {"calibrated_on", "--calibrated-on"}};

/// Every channel is a displacement in mm today (docs/daq-format.md): its record's unit must say so.
/// The channel's kind, checked against the unit given: each kind's values come in its log unit
/// (docs/daq-format.md): mm (displacement), m_s2 (acceleration, also "m/s^2"), c (temperature,
/// also "degC"), percent (humidity, also "%").
daq::Channel check_channel_and_unit(const std::string& channel, const std::string& unit) {
  if (channel.empty()) throw InputError("--channel", "required: the channel the sensor feeds, e.g. top.x");
  const auto ch = daq::parse_channel(channel);
  if (!ch) {
    throw InputError("--channel", fmt::format("expected TABLE.AXIS (displacement, e.g. top.x), TABLE.AXIS.accel, "
                                              "TABLE.temperature or TABLE.humidity; got '{}'", channel));
  }
  const std::string expected(model::log_unit_suffix(ch->quantity));
  if (unit.empty())
    throw InputError("--unit", fmt::format("required: the unit of the channel's values ({} for {})", expected, channel));
  const std::string u = unit == "m/s^2" || unit == "m/s2" ? "m_s2" : unit == "degC" ? "c" : unit == "%" ? "percent" : unit;
  if (u != expected) {
    throw InputError("--unit", fmt::format("channel {} is read in {} (docs/daq-format.md); got unit '{}'", channel,
                                           expected, unit));
  }
  return *ch;
}

void run_add(const SensorArgs& a) {
  if (a.rig.empty()) throw InputError("--rig", "required: the rig the sensor is mounted on (see `rigtwin rig list`)");
  const daq::Channel ch = check_channel_and_unit(a.channel, a.unit);
  if (a.model.empty()) throw InputError("--model", "required: the sensor's model");
  if (a.serial.empty()) throw InputError("--serial", "required: the sensor's serial number");
  if (a.gain.empty()) throw InputError("--gain", "required: the dimensionless gain (calibrated = gain * raw + offset)");
  if (!a.offset_mm.empty() && !a.offset.empty()) throw InputError("--offset", "give --offset or --offset-mm, not both");
  if (!a.offset_mm.empty() && ch.quantity != daq::Quantity::displacement)
    throw InputError("--offset-mm", "only for a displacement channel; give --offset in the channel's unit (--unit)");
  if (a.offset_mm.empty() && a.offset.empty())
    throw InputError("--offset-mm", "required: the offset added after the gain (--offset-mm, or --offset in --unit)");
  if (a.calibrated_on.empty()) throw InputError("--calibrated-on", "required: the calibration date YYYY-MM-DD");
  db::SensorRecordInput in;
  in.rig = a.rig;
  in.channel = a.channel;
  in.model = a.model;
  in.serial = a.serial;
  in.gain = parse_number(a.gain, "--gain");
  // Stored in the channel's SI unit (m, m/s^2, degC, fraction), whatever the flag's unit.
  in.offset_m = a.offset_mm.empty() ? parse_number(a.offset, "--offset") * std::pow(10.0, ch.log_unit_exponent())
                                    : parse_number(a.offset_mm, "--offset-mm") * 1e-3;
  in.unit = a.unit;
  in.calibrated_on = a.calibrated_on;
  in.note = a.note;
  db::SensorRecord stored;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    const std::int64_t id = db::add_sensor_record(conn, in);
    for (const auto& s : db::list_sensor_records(conn, db::require_rig(conn, a.rig).id))
      if (s.id == id) stored = s;
  }, cSensorFlags);
  if (a.json) {
    print_json(sensor_record_json(stored));
  } else {
    std::cout << fmt::format("sensor record {}: rig '{}' {} = {:g} * raw {:+g} mm ({} {}, calibrated {})\n", stored.id,
                             stored.rig_name, stored.channel, stored.gain, stored.offset_m * 1e3, stored.model,
                             stored.serial, stored.calibrated_on);
  }
}

void run_list(const SensorArgs& a) {
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    std::optional<std::int64_t> rig_id;
    if (!a.rig.empty()) rig_id = db::require_rig(conn, a.rig).id;
    const auto records = db::list_sensor_records(conn, rig_id);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& s : records) j.push_back(sensor_record_json(s));
      print_json(j);
      return;
    }
    std::cout << fmt::format("{:>4}  {:<12} {:<9} {:<12} {:<10} {:>10} {:>10}  {:<10} {}\n", "id", "rig", "channel",
                             "model", "serial", "gain", "offset_mm", "calibrated", "");
    for (const auto& s : records) {
      std::cout << fmt::format("{:>4}  {:<12} {:<9} {:<12} {:<10} {:>10.6g} {:>10.6g}  {:<10} {}\n", s.id, s.rig_name,
                               s.channel, s.model, s.serial, s.gain, s.offset_m * 1e3, s.calibrated_on,
                               s.current ? "current" : "superseded");
    }
  }, cSensorFlags);
}

}  // namespace

void add_sensor_command(CLI::App& root) {
  auto a = std::make_shared<SensorArgs>();
  CLI::App* cmd = root.add_subcommand("sensor", "displacement sensors' calibration records, applied by daq record --rig");
  cmd->require_subcommand(1);
  CLI::App* add = cmd->add_subcommand("add", "add a sensor record (supersedes the channel's previous one, kept)");
  add_db_option(add, a->db, "SQLite file");
  add->add_option("--rig", a->rig, "rig name or id");
  add->add_option("--channel", a->channel, "channel the sensor feeds, e.g. top.x");
  add->add_option("--model", a->model, "sensor model");
  add->add_option("--serial", a->serial, "serial number");
  add->add_option("--gain", a->gain, "dimensionless gain: calibrated = gain * raw + offset");
  add->add_option("--offset-mm", a->offset_mm, "offset added after the gain (mm; a displacement channel)");
  add->add_option("--offset", a->offset, "offset added after the gain, in the channel's unit (--unit): any kind");
  add->add_option("--unit", a->unit, "unit of the channel's values: mm (displacement)");
  add->add_option("--calibrated-on", a->calibrated_on, "calibration date YYYY-MM-DD");
  add->add_option("--note", a->note, "free text");
  add->add_flag("--json", a->json, "print JSON");
  add->callback([a] { run_add(*a); });
  CLI::App* list = cmd->add_subcommand("list", "list sensor records, history included (current ones marked)");
  add_db_option(list, a->db, "SQLite file");
  list->add_option("--rig", a->rig, "only this rig (name or id)");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { run_list(*a); });
}

}  // namespace rigtwin::app
