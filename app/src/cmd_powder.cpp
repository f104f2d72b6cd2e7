// `rigtwin powder add|list`: powders with their material (particle density rho_p of Eq. 8) and
// size distribution (Eq. 3-7, or a measured laser-diffraction table).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

struct PowderArgs {
  std::string db = cDefaultDbFile;
  std::string name, material, particle_density_kg_m3, particle_density_u_kg_m3 = "0";
  std::string psd = "mono";
  std::string d_um, mean_um, std_um, geometric_mean_um, geometric_std, table_um, table_percent;
  std::string note;
  bool json = false;
};

double required_um(const std::string& text, const char* flag, const std::string& why) {
  if (text.empty()) throw InputError(flag, "required for " + why);
  return require_positive(parse_number(text, flag), flag) * 1e-6;
}

nlohmann::ordered_json to_json(const db::Powder& p) {
  nlohmann::ordered_json j;
  j["powder_id"] = p.id;
  j["name"] = p.name;
  j["material"] = p.material_key;
  j["particle_density_kg_m3"] = p.particle_density_kg_m3;
  j["particle_density_uncertainty_kg_m3"] = p.particle_density_uncertainty_kg_m3;
  j["psd"] = db::to_string(p.psd_kind);
  switch (p.psd_kind) {
    case db::PsdKind::mono: j["diameter_um"] = p.psd_diameter_m * 1e6; break;
    case db::PsdKind::gaussian:
      j["mean_um"] = p.psd_mean_m * 1e6;
      j["std_um"] = p.psd_std_m * 1e6;
      break;
    case db::PsdKind::lognormal:
      j["geometric_mean_um"] = p.psd_geometric_mean_m * 1e6;
      j["geometric_std"] = p.psd_geometric_std;
      break;
    case db::PsdKind::measured: {
      auto& t = j["table"] = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < p.psd_table_diameter_m.size(); ++i)
        t.push_back({{"diameter_um", p.psd_table_diameter_m[i] * 1e6},
                     {"cumulative_percent", p.psd_table_cumulative_percent[i]}});
      break;
    }
  }
  j["note"] = p.note;
  return j;
}

std::string psd_text(const db::Powder& p) {
  switch (p.psd_kind) {
    case db::PsdKind::mono: return fmt::format("mono d = {:.6g} um", p.psd_diameter_m * 1e6);
    case db::PsdKind::gaussian: return fmt::format("gaussian {:.6g} +- {:.6g} um", p.psd_mean_m * 1e6, p.psd_std_m * 1e6);
    case db::PsdKind::lognormal:
      return fmt::format("lognormal d_g = {:.6g} um, sigma_g = {:.6g}", p.psd_geometric_mean_m * 1e6, p.psd_geometric_std);
    case db::PsdKind::measured: return fmt::format("measured table, {} points", p.psd_table_diameter_m.size());
  }
  return {};
}

void run_add(const PowderArgs& a) {
  if (a.name.empty()) throw InputError("--name", "required: a name for the powder");
  if (a.material.empty()) throw InputError("--material", "required: a material catalogue key, e.g. 316L");
  db::Powder p;
  p.name = a.name;
  p.material_key = a.material;
  if (!a.particle_density_kg_m3.empty())
    p.particle_density_kg_m3 =
        require_positive(parse_number(a.particle_density_kg_m3, "--particle-density-kg-m3"), "--particle-density-kg-m3");
  p.particle_density_uncertainty_kg_m3 =
      require_non_negative(parse_number(a.particle_density_u_kg_m3, "--particle-density-uncertainty-kg-m3"),
                           "--particle-density-uncertainty-kg-m3");
  p.psd_kind = db::psd_kind_from_string(a.psd);
  switch (p.psd_kind) {
    case db::PsdKind::mono: p.psd_diameter_m = required_um(a.d_um, "--diameter-um", "--psd mono"); break;
    case db::PsdKind::gaussian:
      p.psd_mean_m = required_um(a.mean_um, "--mean-um", "--psd gaussian");
      p.psd_std_m = required_um(a.std_um, "--std-um", "--psd gaussian");
      break;
    case db::PsdKind::lognormal:
      p.psd_geometric_mean_m = required_um(a.geometric_mean_um, "--geometric-mean-um", "--psd lognormal");
      if (a.geometric_std.empty()) throw InputError("--geometric-std", "required for --psd lognormal (> 1)");
      p.psd_geometric_std = parse_number(a.geometric_std, "--geometric-std");
      if (!(p.psd_geometric_std > 1.0)) throw InputError("--geometric-std", "must be > 1, got '" + a.geometric_std + "'");
      break;
    case db::PsdKind::measured: {
      if (a.table_um.empty()) throw InputError("--table-um", "required for --psd measured: sizes (um)");
      if (a.table_percent.empty()) throw InputError("--table-percent", "required for --psd measured: cumulative %");
      for (double d : parse_number_list(a.table_um, "--table-um")) p.psd_table_diameter_m.push_back(d * 1e-6);
      p.psd_table_cumulative_percent = parse_number_list(a.table_percent, "--table-percent");
      break;
    }
  }
  p.note = a.note;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    try {
      p.id = db::add_powder(conn, p);
    } catch (const InputError& e) {
      // db field names -> the flags they came from.
      const std::string& w = e.where();
      if (w == "powder.name") throw InputError("--name", error_message_of(e));
      if (w.starts_with("psd") || w.starts_with("diameter") || w.starts_with("cumulative"))
        throw InputError(p.psd_kind == db::PsdKind::measured ? "--table-um/--table-percent" : "--psd", error_message_of(e));
      if (w == "--material" || w.find("material") != std::string::npos) throw InputError("--material", error_message_of(e));
      throw;
    }
    p = *db::find_powder(conn, std::to_string(p.id));
  });
  if (a.json) {
    print_json(to_json(p));
  } else {
    std::cout << fmt::format("powder {} '{}' added: {} ({:.6g} kg/m^3), {}\n", p.id, p.name, p.material_key,
                             p.particle_density_kg_m3, psd_text(p));
  }
}

void run_list(const PowderArgs& a) {
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto all = db::list_powders(conn);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& p : all) j.push_back(to_json(p));
      print_json(j);
      return;
    }
    std::cout << fmt::format("{:>4}  {:<20} {:<10} {:>10}  {}\n", "id", "name", "material", "rho_kg_m3", "psd");
    for (const auto& p : all)
      std::cout << fmt::format("{:>4}  {:<20} {:<10} {:>10.1f}  {}\n", p.id, p.name, p.material_key,
                               p.particle_density_kg_m3, psd_text(p));
  });
}

}  // namespace

void add_powder_command(CLI::App& root) {
  auto a = std::make_shared<PowderArgs>();
  CLI::App* cmd = root.add_subcommand("powder", "powders: material and particle size distribution");
  cmd->require_subcommand(1);
  CLI::App* add = cmd->add_subcommand("add", "add a powder");
  add_db_option(add, a->db, "SQLite file");
  add->add_option("--name", a->name, "unique name");
  add->add_option("--material", a->material, "material catalogue key (316L, iron, ...)");
  add->add_option("--particle-density-kg-m3", a->particle_density_kg_m3,
                  "measured particle density (default: the catalogue's)");
  add->add_option("--particle-density-uncertainty-kg-m3", a->particle_density_u_kg_m3,
                  "standard uncertainty of the particle density")
      ->capture_default_str();
  add->add_option("--psd", a->psd, "mono|gaussian|lognormal|measured")->capture_default_str();
  add->add_option("--diameter-um", a->d_um, "mono: particle diameter (um)");
  add->add_option("--mean-um", a->mean_um, "gaussian: mean diameter (um)");
  add->add_option("--std-um", a->std_um, "gaussian: standard deviation (um)");
  add->add_option("--geometric-mean-um", a->geometric_mean_um, "lognormal: geometric mean d_g (um)");
  add->add_option("--geometric-std", a->geometric_std, "lognormal: geometric standard deviation sigma_g (> 1)");
  add->add_option("--table-um", a->table_um, "measured: sizes, increasing (um)");
  add->add_option("--table-percent", a->table_percent, "measured: cumulative % passing at each size");
  add->add_option("--note", a->note, "free text");
  add->add_flag("--json", a->json, "print JSON");
  add->callback([a] { run_add(*a); });
  CLI::App* list = cmd->add_subcommand("list", "list powders");
  add_db_option(list, a->db, "SQLite file");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { run_list(*a); });
}

}  // namespace rigtwin::app
