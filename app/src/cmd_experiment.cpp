// `rigtwin experiment add|list|show|export` (import, edit, delete, history: cmd_experiment_edit.cpp): packing experiments in the project's SQLite file,
// with their Eq. 8 densities (seed paper) computed and stored at insert time. Inputs in lab units
// (g, mm, Hz), checked here so every error names the flag; nothing is written on bad input.
#include <fmt/format.h>

#include <array>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "experiment_cli.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

constexpr std::array<const char*, 3> cAxes = {"x", "y", "z"};

struct ExperimentArgs {
  std::string db = cDefaultDbFile;
  // add
  std::string rig = "yang2020", powder, container, mass_g, balance_resolution_g = "0.01";
  std::string heights_before_mm, heights_after_mm;
  std::array<std::string, 3> inverter_hz{"0", "0", "0"};
  std::array<std::string, 3> eccentric{"0", "0", "0"};
  std::string table = "top", duration_s = "0", operator_name, note, time;
  // show / export
  std::string id;
  std::vector<std::string> ids;
  std::string out;
  bool json = false;
};


nlohmann::ordered_json to_json(const db::Experiment& e) {
  nlohmann::ordered_json j;
  j["experiment_id"] = e.id;
  j["created_at"] = e.created_at;
  j["rig"] = e.rig_name;
  j["powder"] = e.powder_name;
  j["container"] = e.container_name;
  j["powder_mass_g"] = e.powder_mass_kg * 1e3;
  j["balance_resolution_g"] = e.balance_resolution_kg * 1e3;
  j["particle_density_kg_m3"] = e.particle_density_kg_m3;
  j["container_diameter_mm"] = e.container_diameter_m * 1e3;
  for (std::size_t a = 0; a < 3; ++a) {
    j[std::string("inverter_frequency_") + cAxes[a] + "_hz"] = e.inverter_frequency_hz[a];
    j[std::string("eccentric_setting_") + cAxes[a]] = e.eccentric_setting[a];
  }
  j["vibration_duration_s"] = e.vibration_duration_s;
  j["carrying_table"] = std::string(model::to_string(e.table));
  j["operator"] = e.operator_name;
  j["note"] = e.note;
  auto& phases = j["phases"] = nlohmann::ordered_json::array();
  for (const auto& p : e.phases) {
    nlohmann::ordered_json ph;
    ph["phase"] = p.phase;
    auto& h = ph["heights_mm"] = nlohmann::ordered_json::array();
    for (double v : p.heights_m) h.push_back(v * 1e3);
    ph["mean_height_mm"] = p.density.mean_height_m * 1e3;
    ph["height_std_mm"] = p.density.height_std_m * 1e3;
    ph["packing_density"] = p.density.packing_density;
    ph["standard_uncertainty"] = p.density.standard_uncertainty;
    ph["bulk_density_kg_m3"] = p.density.bulk_density_kg_m3;
    ph["container_volume_cm3"] = p.density.container_volume_m3 * 1e6;
    phases.push_back(std::move(ph));
  }
  return j;
}

void print_text(const db::Experiment& e) {
  std::cout << fmt::format("experiment {}  ({} UTC)\n", e.id, e.created_at);
  std::cout << fmt::format("  rig {}, table {}, powder {}, container {} (D = {:.6g} mm)\n", e.rig_name,
                           model::to_string(e.table), e.powder_name, e.container_name, e.container_diameter_m * 1e3);
  std::cout << fmt::format("  mass {:.6g} g (balance {:.6g} g), particle density {:.6g} kg/m^3\n", e.powder_mass_kg * 1e3,
                           e.balance_resolution_kg * 1e3, e.particle_density_kg_m3);
  std::cout << fmt::format("  inverter x/y/z {}/{}/{} Hz, eccentric x/y/z {}/{}/{}, vibrated {} s\n",
                           e.inverter_frequency_hz[0], e.inverter_frequency_hz[1], e.inverter_frequency_hz[2],
                           e.eccentric_setting[0], e.eccentric_setting[1], e.eccentric_setting[2],
                           e.vibration_duration_s);
  if (!e.operator_name.empty() || !e.note.empty())
    std::cout << fmt::format("  operator {}; note: {}\n", e.operator_name, e.note);
  for (const auto& p : e.phases)
    std::cout << fmt::format("  {:<6} packing_density {:.5f} +- {:.5f} (k = 1)  H = {:.3f} +- {:.3f} mm ({} readings)\n",
                             p.phase, p.density.packing_density, p.density.standard_uncertainty,
                             p.density.mean_height_m * 1e3, p.density.height_std_m * 1e3, p.heights_m.size());
}

void run_add(const ExperimentArgs& a) {
  // Every flag is parsed before the file is touched.
  if (a.powder.empty()) throw InputError("--powder", "required: a powder name or id (see `rigtwin powder list`)");
  if (a.container.empty())
    throw InputError("--container", "required: a container name or id (see `rigtwin container list`)");
  if (a.mass_g.empty()) throw InputError("--mass-g", "required: the powder mass poured in (g)");
  if (a.heights_before_mm.empty())
    throw InputError("--heights-before-mm", "required: the bed heights before vibration (mm)");
  db::ExperimentInput in;
  in.rig = a.rig;
  in.powder = a.powder;
  in.container = a.container;
  in.powder_mass_kg = require_positive(parse_number(a.mass_g, "--mass-g"), "--mass-g") * 1e-3;
  in.balance_resolution_kg =
      require_non_negative(parse_number(a.balance_resolution_g, "--balance-resolution-g"), "--balance-resolution-g") *
      1e-3;
  in.heights_before_m = parse_heights_mm(a.heights_before_mm, "--heights-before-mm");
  if (!a.heights_after_mm.empty()) in.heights_after_m = parse_heights_mm(a.heights_after_mm, "--heights-after-mm");
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string hz = std::string("--inverter-hz-") + cAxes[i];
    in.inverter_frequency_hz[i] = require_non_negative(parse_number(a.inverter_hz[i], hz), hz);
    in.eccentric_setting[i] = parse_number(a.eccentric[i], std::string("--eccentric-") + cAxes[i]);
  }
  in.table = db::carrying_table_from_string(a.table);
  in.vibration_duration_s = require_non_negative(parse_number(a.duration_s, "--duration-s"), "--duration-s");
  in.operator_name = a.operator_name;
  in.note = a.note;
  in.performed_at = a.time;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    std::int64_t id = 0;
    try {
      id = db::add_experiment(conn, in);
    } catch (const InputError& e) {
      throw InputError(experiment_flag_for(e.where()), error_message_of(e));
    }
    const auto e = db::get_experiment(conn, id);
    if (a.json) print_json(to_json(e));
    else print_text(e);
  });
}

void run_list(const ExperimentArgs& a) {
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto all = db::list_experiments(conn);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& e : all) j.push_back(to_json(e));
      print_json(j);
      return;
    }
    std::cout << fmt::format("{:>4}  {:<24} {:<16} {:<12} {:>9}  {:>18}  {:>18}\n", "id", "created_at", "powder",
                             "container", "mass_g", "before", "after");
    for (const auto& e : all) {
      std::array<std::string, 2> rho{"-", "-"};
      for (const auto& p : e.phases)
        rho[p.phase == "after" ? 1 : 0] =
            fmt::format("{:.4f} +- {:.4f}", p.density.packing_density, p.density.standard_uncertainty);
      std::cout << fmt::format("{:>4}  {:<24} {:<16} {:<12} {:>9.3f}  {:>18}  {:>18}\n", e.id, e.created_at,
                               e.powder_name, e.container_name, e.powder_mass_kg * 1e3, rho[0], rho[1]);
    }
  });
}

void run_show(const ExperimentArgs& a) {
  if (a.id.empty()) throw InputError("ID", "required: the experiment id (see `rigtwin experiment list`)");
  const auto id = parse_experiment_id(a.id, "ID");
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    db::Experiment e;
    try {
      e = db::get_experiment(conn, id);
    } catch (const InputError& err) {
      throw InputError("ID", error_message_of(err));
    }
    if (a.json) print_json(to_json(e));
    else print_text(e);
  });
}

void run_export(const ExperimentArgs& a) {
  std::vector<std::int64_t> ids;
  for (const auto& s : a.ids) ids.push_back(parse_experiment_id(s, "--id"));
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    for (auto id : ids) {
      try {
        (void)db::get_experiment(conn, id);
      } catch (const InputError& err) {
        throw InputError("--id", error_message_of(err));
      }
    }
    if (a.out.empty() || a.out == "-") {
      db::export_experiments_csv(conn, std::cout, ids);
      return;
    }
    // Written to a temporary then renamed, so a failed export never leaves half a CSV.
    const std::string tmp = a.out + ".part";
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) throw InputError("--out", "cannot write '" + a.out + "'");
      db::export_experiments_csv(conn, f, ids);
      f.close();
      if (!f) throw InputError("--out", "writing '" + a.out + "' failed");
    }
    if (std::rename(tmp.c_str(), a.out.c_str()) != 0) {
      std::remove(tmp.c_str());
      throw InputError("--out", "cannot write '" + a.out + "'");
    }
  });
}

}  // namespace

std::string experiment_flag_for(const std::string& field) {
  static const std::map<std::string, std::string> cFlags = {
      {"powder_mass_kg", "--mass-g"},
      {"balance_resolution_kg", "--balance-resolution-g"},
      {"heights_before_m", "--heights-before-mm"},
      {"heights_after_m", "--heights-after-mm"},
      {"vibration_duration_s", "--duration-s"},
      {"inverter_frequency_x_hz", "--inverter-hz-x"},
      {"inverter_frequency_y_hz", "--inverter-hz-y"},
      {"inverter_frequency_z_hz", "--inverter-hz-z"},
      {"eccentric_setting_x", "--eccentric-x"},
      {"eccentric_setting_y", "--eccentric-y"},
      {"eccentric_setting_z", "--eccentric-z"},
      {"rig", "--rig"},
      {"powder", "--powder"},
      {"container", "--container"},
      {"experiment", "ID"},
      {"performed_at", "--time"},
  };
  const auto bracket = field.find('[');
  const auto it = cFlags.find(field.substr(0, bracket));
  if (it == cFlags.end()) return field;
  return it->second + (bracket == std::string::npos ? "" : field.substr(bracket));
}

std::int64_t parse_experiment_id(const std::string& text, const char* what) {
  const double v = parse_number(text, what);
  if (!(v >= 1.0) || v != static_cast<double>(static_cast<std::int64_t>(v)))
    throw InputError(what, "expected an experiment id (a whole number >= 1), got '" + text + "'");
  return static_cast<std::int64_t>(v);
}

std::vector<double> parse_heights_mm(const std::string& text, const char* flag) {
  std::vector<double> out;
  const auto mm = parse_number_list(text, flag);
  for (std::size_t i = 0; i < mm.size(); ++i)
    out.push_back(require_positive(mm[i], std::string(flag) + "[" + std::to_string(i) + "]") * 1e-3);
  return out;
}

void add_experiment_command(CLI::App& root) {
  auto a = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = root.add_subcommand("experiment", "packing experiments stored in an SQLite file (Eq. 8)");
  cmd->require_subcommand(1);

  CLI::App* add = cmd->add_subcommand("add", "record an experiment; computes and stores its Eq. 8 densities");
  add_db_option(add, a->db, "SQLite file (created if missing)");
  add->add_option("--rig", a->rig, "rig name or id (the paper's rig is seeded on first use)")->capture_default_str();
  add->add_option("--powder", a->powder, "powder name or id");
  add->add_option("--container", a->container, "container name or id");
  add->add_option("--mass-g", a->mass_g, "powder mass m_p (g)");
  add->add_option("--balance-resolution-g", a->balance_resolution_g, "balance resolution (g)")->capture_default_str();
  add->add_option("--heights-before-mm", a->heights_before_mm, "bed heights before vibration, comma-separated (mm)");
  add->add_option("--heights-after-mm", a->heights_after_mm, "bed heights after vibration, comma-separated (mm)");
  for (std::size_t i = 0; i < 3; ++i) {
    add->add_option(std::string("--inverter-hz-") + cAxes[i], a->inverter_hz[i],
                    std::string("inverter frequency of the ") + cAxes[i] + " motor (Hz, 0 = off)")
        ->capture_default_str();
    add->add_option(std::string("--eccentric-") + cAxes[i], a->eccentric[i],
                    std::string("eccentric-block setting of the ") + cAxes[i] + " motor")
        ->capture_default_str();
  }
  add->add_option("--table", a->table, "carrying table: top|middle|bottom")->capture_default_str();
  add->add_option("--duration-s", a->duration_s, "vibration duration (s)")->capture_default_str();
  add->add_option("--operator", a->operator_name, "who ran it");
  add->add_option("--note", a->note, "free text");
  add->add_option("--time", a->time, "when it was done (UTC: YYYY-MM-DD[ HH:MM[:SS]] or ISO 8601 with offset; default now)");
  add->add_flag("--json", a->json, "print the stored experiment as JSON");
  add->callback([a] { run_add(*a); });

  CLI::App* list = cmd->add_subcommand("list", "list experiments with their densities");
  add_db_option(list, a->db, "SQLite file");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { run_list(*a); });

  CLI::App* show = cmd->add_subcommand("show", "one experiment with its Eq. 8 densities +- uncertainty");
  show->add_option("ID", a->id, "experiment id");
  add_db_option(show, a->db, "SQLite file");
  show->add_flag("--json", a->json, "print JSON");
  show->callback([a] { run_show(*a); });

  CLI::App* exp = cmd->add_subcommand("export", "write experiments as CSV (one row per phase, SI units)");
  add_db_option(exp, a->db, "SQLite file");
  exp->add_option("--id", a->ids, "only these experiment ids (repeatable)");
  exp->add_option("--out", a->out, "CSV file (default: stdout)");
  exp->callback([a] { run_export(*a); });

  add_experiment_edit_subcommands(*cmd);
}

}  // namespace rigtwin::app
