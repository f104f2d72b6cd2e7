// `rigtwin container add|list`: the containers powder is poured into (inner diameter D of Eq. 8).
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

struct ContainerArgs {
  std::string db = cDefaultDbFile;
  std::string name, diameter_mm, height_mm, tolerance_mm = "0.05", note;
  bool json = false;
};

nlohmann::ordered_json to_json(const db::Container& c) {
  nlohmann::ordered_json j;
  j["container_id"] = c.id;
  j["name"] = c.name;
  j["inner_diameter_mm"] = c.inner_diameter_m * 1e3;
  j["height_mm"] = c.height_m * 1e3;
  j["diameter_tolerance_mm"] = c.diameter_tolerance_m * 1e3;
  j["note"] = c.note;
  return j;
}

void run_add(const ContainerArgs& a) {
  if (a.name.empty()) throw InputError("--name", "required: a name for the container");
  if (a.diameter_mm.empty()) throw InputError("--diameter-mm", "required: the inner diameter (mm)");
  if (a.height_mm.empty()) throw InputError("--height-mm", "required: the inner height (mm)");
  db::Container c;
  c.name = a.name;
  c.inner_diameter_m = require_positive(parse_number(a.diameter_mm, "--diameter-mm"), "--diameter-mm") * 1e-3;
  c.height_m = require_positive(parse_number(a.height_mm, "--height-mm"), "--height-mm") * 1e-3;
  c.diameter_tolerance_m =
      require_non_negative(parse_number(a.tolerance_mm, "--diameter-tolerance-mm"), "--diameter-tolerance-mm") * 1e-3;
  c.note = a.note;
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    try {
      c.id = db::add_container(conn, c);
    } catch (const InputError& e) {
      if (e.where() == "container.name") throw InputError("--name", std::string(e.what()).substr(e.where().size() + 2));
      throw;
    }
  });
  if (a.json) {
    print_json(to_json(c));
  } else {
    std::cout << fmt::format("container {} '{}' added: D = {:.6g} mm, height {:.6g} mm\n", c.id, c.name,
                             c.inner_diameter_m * 1e3, c.height_m * 1e3);
  }
}

void run_list(const ContainerArgs& a) {
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto all = db::list_containers(conn);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& c : all) j.push_back(to_json(c));
      print_json(j);
      return;
    }
    std::cout << fmt::format("{:>4}  {:<20} {:>10} {:>10} {:>8}\n", "id", "name", "D_mm", "height_mm", "tol_mm");
    for (const auto& c : all)
      std::cout << fmt::format("{:>4}  {:<20} {:>10.3f} {:>10.3f} {:>8.3f}\n", c.id, c.name, c.inner_diameter_m * 1e3,
                               c.height_m * 1e3, c.diameter_tolerance_m * 1e3);
  });
}

}  // namespace

void add_container_command(CLI::App& root) {
  auto a = std::make_shared<ContainerArgs>();
  CLI::App* cmd = root.add_subcommand("container", "containers for packing experiments (Eq. 8's D)");
  cmd->require_subcommand(1);
  CLI::App* add = cmd->add_subcommand("add", "add a container");
  add_db_option(add, a->db, "SQLite file");
  add->add_option("--name", a->name, "unique name");
  add->add_option("--diameter-mm", a->diameter_mm, "inner diameter D (mm)");
  add->add_option("--height-mm", a->height_mm, "inner height (mm)");
  add->add_option("--diameter-tolerance-mm", a->tolerance_mm, "+- tolerance of D (mm)")->capture_default_str();
  add->add_option("--note", a->note, "free text");
  add->add_flag("--json", a->json, "print JSON");
  add->callback([a] { run_add(*a); });
  CLI::App* list = cmd->add_subcommand("list", "list containers");
  add_db_option(list, a->db, "SQLite file");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { run_list(*a); });
}

}  // namespace rigtwin::app
