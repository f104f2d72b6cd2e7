// `rigtwin rig add|list|show|set-motor|calibrate-eccentric` (issue 18): the lab's rigs, their
// motor nameplates (Eq. 2's N_e, f_e) and their eccentric calibrations with date and history (an
// experiment's amplitude comes from the calibration valid at its date; see rig_records.hpp).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rig_json.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::app {

namespace {

struct RigArgs {
  std::string db = cDefaultDbFile;
  std::string name, tables = "3", heights_per_phase = "10", note;
  std::string target;  // show NAME|ID
  std::string rig, axis, rated_speed_rpm, rated_frequency_hz;
  std::string points, reference_load_kg = "0", date;
  bool json = false;
};

/// Flag names for the db layer's field names on these commands.
const FlagNames cRigFlags = {{"rig", "--rig"},
                             {"rig.name", "--name"},
                             {"rig.table_count", "--tables"},
                             {"rig.protocol_height_count", "--heights-per-phase"},
                             {"axis", "--axis"},
                             {"calibrated_on", "--date"},
                             {"reference_load_kg", "--reference-load-kg"},
                             {"rated_speed_rpm", "--rated-speed-rpm"},
                             {"rated_frequency_hz", "--rated-frequency-hz"}};

int parse_count(const std::string& text, const char* flag) {
  const auto v = model::parse_integer(text);
  if (!v || *v < 1 || *v > 1000) throw InputError(flag, fmt::format("expected an integer from 1 to 1000, got '{}'", text));
  return static_cast<int>(*v);
}

char parse_axis(const std::string& text) {
  if (text != "x" && text != "y" && text != "z") throw InputError("--axis", fmt::format("expected x, y or z, got '{}'", text));
  return text[0];
}

/// "0:0,50:0.25,100:0.5": setting ':' amplitude in mm, pairs separated by commas or spaces.
std::vector<db::EccentricAxisPoint> parse_points(const std::string& text, double reference_load_kg) {
  std::vector<db::EccentricAxisPoint> out;
  for (const std::string& item : split_names(text)) {
    const std::string where = fmt::format("--points[{}]", out.size());
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      throw InputError(where, fmt::format("expected SETTING:AMPLITUDE_MM, got '{}'", item));
    const double setting = parse_number(item.substr(0, colon), where);
    const double amp_mm = require_non_negative(parse_number(item.substr(colon + 1), where), where);
    for (const auto& p : out)
      if (p.setting == setting) throw InputError(where, fmt::format("setting {} is given twice", setting));
    out.push_back({setting, amp_mm * 1e-3, reference_load_kg});
  }
  if (out.empty()) throw InputError("--points", "expected at least one SETTING:AMPLITUDE_MM pair, e.g. 0:0,100:0.5");
  return out;
}

nlohmann::ordered_json rig_json(db::Connection& conn, const db::Rig& rig, bool with_records) {
  nlohmann::ordered_json j;
  j["rig_id"] = rig.id;
  j["name"] = rig.name;
  j["table_count"] = rig.table_count;
  j["heights_per_phase"] = rig.protocol_height_count;
  j["note"] = rig.note;
  nlohmann::ordered_json motors = nlohmann::ordered_json::array();
  for (const auto& m : rig.motors) motors.push_back(motor_json(m));
  j["motors"] = std::move(motors);
  if (!with_records) return j;
  const auto history = db::list_eccentric_calibrations(conn, rig.id);
  nlohmann::ordered_json current = nlohmann::ordered_json::array(), all = nlohmann::ordered_json::array();
  for (const char axis : {'x', 'y', 'z'}) {
    // The newest calibration of the axis: the one valid today and for a new experiment.
    if (const auto c = db::eccentric_calibration_at(conn, rig.id, axis, "9999-12-31")) current.push_back(eccentric_calibration_json(*c));
  }
  for (const auto& c : history) all.push_back(eccentric_calibration_json(c));
  j["eccentric_calibration"] = {{"current", std::move(current)}, {"history", std::move(all)}};
  nlohmann::ordered_json sensors_now = nlohmann::ordered_json::array(), sensors_all = nlohmann::ordered_json::array();
  for (const auto& s : db::list_sensor_records(conn, rig.id)) {
    if (s.current) sensors_now.push_back(sensor_record_json(s));
    sensors_all.push_back(sensor_record_json(s));
  }
  j["sensors"] = {{"current", std::move(sensors_now)}, {"history", std::move(sensors_all)}};
  return j;
}

void run_add(const RigArgs& a) {
  if (a.name.empty()) throw InputError("--name", "required: a name for the rig");
  db::Rig rig;
  rig.name = a.name;
  rig.table_count = parse_count(a.tables, "--tables");
  rig.protocol_height_count = parse_count(a.heights_per_phase, "--heights-per-phase");
  rig.note = a.note;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    rig.id = db::add_rig(conn, rig);
    if (a.json) print_json(rig_json(conn, rig, false));
  }, cRigFlags);
  if (!a.json) {
    std::cout << fmt::format("rig {} '{}' added: {} tables, {} heights per phase; set its motors with `rigtwin rig "
                             "set-motor`\n", rig.id, rig.name, rig.table_count, rig.protocol_height_count);
  }
}

void run_list(const RigArgs& a) {
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto rigs = db::list_rigs(conn);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& r : rigs) j.push_back(rig_json(conn, r, false));
      print_json(j);
      return;
    }
    std::cout << fmt::format("{:>4}  {:<20} {:>6} {:>7} {:>7}  {}\n", "id", "name", "tables", "heights", "motors", "note");
    for (const auto& r : rigs) {
      std::string axes;
      for (const auto& m : r.motors) axes += m.axis;
      std::cout << fmt::format("{:>4}  {:<20} {:>6} {:>7} {:>7}  {}\n", r.id, r.name, r.table_count,
                               r.protocol_height_count, axes.empty() ? "-" : axes, r.note.substr(0, 60));
    }
  });
}

void print_rig_text(db::Connection& conn, const db::Rig& rig) {
  std::cout << fmt::format("rig {} '{}': {} tables, {} heights per phase\n", rig.id, rig.name, rig.table_count,
                           rig.protocol_height_count);
  if (!rig.note.empty()) std::cout << "  " << rig.note << '\n';
  std::cout << "motors:\n";
  for (const auto& m : rig.motors)
    std::cout << fmt::format("  {}  {:g} r/min at {:g} Hz  {}\n", m.axis, m.rated_speed_rpm, m.rated_frequency_hz, m.note);
  std::cout << "eccentric calibrations (newest of each axis is current):\n";
  for (const auto& c : db::list_eccentric_calibrations(conn, rig.id)) {
    std::string pts;
    for (const auto& p : c.points) pts += fmt::format("{}{:g}:{:g}", pts.empty() ? "" : ",", p.setting, p.amplitude_m * 1e3);
    std::cout << fmt::format("  #{} {} {}  setting:amplitude_mm {}  {}\n", c.id, c.axis,
                             c.calibrated_on.value_or("undated"), pts, c.note);
  }
  std::cout << "sensors:\n";
  for (const auto& s : db::list_sensor_records(conn, rig.id)) {
    std::cout << fmt::format("  #{} {:<9} {} {}  gain {:g} offset {:g} mm ({})  calibrated {}{}\n", s.id, s.channel,
                             s.model, s.serial, s.gain, s.offset_m * 1e3, s.unit, s.calibrated_on,
                             s.current ? "" : "  (superseded)");
  }
}

void run_show(const RigArgs& a) {
  if (a.target.empty()) throw InputError("NAME|ID", "required: the rig to show (see `rigtwin rig list`)");
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto rig = db::find_rig(conn, a.target);
    if (!rig) throw InputError("NAME|ID", fmt::format("rig '{}' not found (see `rigtwin rig list`)", a.target));
    if (a.json) {
      print_json(rig_json(conn, *rig, true));
    } else {
      print_rig_text(conn, *rig);
    }
  });
}

void run_set_motor(const RigArgs& a) {
  if (a.rig.empty()) throw InputError("--rig", "required: the rig's name or id (see `rigtwin rig list`)");
  db::RigMotor m;
  m.axis = parse_axis(a.axis);
  if (a.rated_speed_rpm.empty()) throw InputError("--rated-speed-rpm", "required: the nameplate speed N_e (r/min)");
  if (a.rated_frequency_hz.empty()) throw InputError("--rated-frequency-hz", "required: the nameplate frequency f_e (Hz)");
  m.rated_speed_rpm = require_positive(parse_number(a.rated_speed_rpm, "--rated-speed-rpm"), "--rated-speed-rpm");
  m.rated_frequency_hz =
      require_positive(parse_number(a.rated_frequency_hz, "--rated-frequency-hz"), "--rated-frequency-hz");
  m.note = a.note;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    db::set_rig_motor(conn, a.rig, m);
  }, cRigFlags);
  if (a.json) {
    nlohmann::ordered_json j = motor_json(m);
    j["rig"] = a.rig;
    print_json(j);
  } else {
    std::cout << fmt::format("rig '{}': {} motor {:g} r/min at {:g} Hz\n", a.rig, m.axis, m.rated_speed_rpm,
                             m.rated_frequency_hz);
  }
}

void run_calibrate(const RigArgs& a) {
  if (a.rig.empty()) throw InputError("--rig", "required: the rig's name or id (see `rigtwin rig list`)");
  db::EccentricCalibrationInput in;
  in.rig = a.rig;
  in.axis = parse_axis(a.axis);
  const double load_kg =
      require_non_negative(parse_number(a.reference_load_kg, "--reference-load-kg"), "--reference-load-kg");
  in.points = parse_points(a.points, load_kg);
  in.calibrated_on = a.date.empty() ? utc_today() : a.date;
  db::require_iso_date(in.calibrated_on, "--date");
  in.note = a.note;
  std::optional<db::EccentricCalibrationRecord> stored;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    const std::int64_t id = db::add_eccentric_calibration(conn, in);
    const db::Rig rig = db::require_rig(conn, a.rig);
    for (const auto& c : db::list_eccentric_calibrations(conn, rig.id))
      if (c.id == id) stored = c;
  }, cRigFlags);
  if (a.json) {
    nlohmann::ordered_json j = eccentric_calibration_json(*stored);
    j["rig"] = a.rig;
    print_json(j);
  } else {
    std::cout << fmt::format("rig '{}': eccentric calibration {} of axis {} dated {} ({} points); older ones kept\n",
                             a.rig, stored->id, stored->axis, in.calibrated_on, stored->points.size());
  }
}

}  // namespace

void add_rig_command(CLI::App& root) {
  auto a = std::make_shared<RigArgs>();
  CLI::App* cmd = root.add_subcommand("rig", "rigs: motor nameplates, dated eccentric calibrations, sensors");
  cmd->require_subcommand(1);

  CLI::App* add = cmd->add_subcommand("add", "add a rig");
  add_db_option(add, a->db, "SQLite file (created if missing)");
  add->add_option("--name", a->name, "unique name");
  add->add_option("--tables", a->tables, "carrying tables (integer)")->capture_default_str();
  add->add_option("--heights-per-phase", a->heights_per_phase, "bed heights read per phase (integer; paper: 10)")
      ->capture_default_str();
  add->add_option("--note", a->note, "free text");
  add->add_flag("--json", a->json, "print JSON");
  add->callback([a] { run_add(*a); });

  CLI::App* list = cmd->add_subcommand("list", "list rigs with their motors");
  add_db_option(list, a->db, "SQLite file");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { run_list(*a); });

  CLI::App* show = cmd->add_subcommand("show", "one rig: motors, eccentric calibrations (current and history), sensors");
  show->add_option("NAME|ID", a->target, "rig name or id");
  add_db_option(show, a->db, "SQLite file");
  show->add_flag("--json", a->json, "print JSON");
  show->callback([a] { run_show(*a); });

  CLI::App* motor = cmd->add_subcommand("set-motor", "set (or replace) the nameplate of one axis's motor (Eq. 2)");
  add_db_option(motor, a->db, "SQLite file");
  motor->add_option("--rig", a->rig, "rig name or id");
  motor->add_option("--axis", a->axis, "x, y or z");
  motor->add_option("--rated-speed-rpm", a->rated_speed_rpm, "nameplate speed N_e (r/min)");
  motor->add_option("--rated-frequency-hz", a->rated_frequency_hz, "nameplate frequency f_e (Hz)");
  motor->add_option("--note", a->note, "free text");
  motor->add_flag("--json", a->json, "print JSON");
  motor->callback([a] { run_set_motor(*a); });

  CLI::App* cal = cmd->add_subcommand(
      "calibrate-eccentric", "add a dated eccentric calibration of one axis (setting -> amplitude); older ones stay");
  add_db_option(cal, a->db, "SQLite file");
  cal->add_option("--rig", a->rig, "rig name or id");
  cal->add_option("--axis", a->axis, "x, y or z");
  cal->add_option("--points", a->points, "SETTING:AMPLITUDE_MM pairs, comma-separated, e.g. 0:0,50:0.25,100:0.5");
  cal->add_option("--reference-load-kg", a->reference_load_kg, "load on the table when measured (kg)")
      ->capture_default_str();
  cal->add_option("--date", a->date, "calibration date YYYY-MM-DD (default: today, UTC)");
  cal->add_option("--note", a->note, "free text");
  cal->add_flag("--json", a->json, "print JSON");
  cal->callback([a] { run_calibrate(*a); });
}

}  // namespace rigtwin::app
