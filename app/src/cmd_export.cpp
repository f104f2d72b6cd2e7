// `rigtwin export`: CSV of any stored table or of a simulation's time series, the scene text of
// a simulation (to rerun it with `rigtwin sim run`), and the VTK files of a twin run for
// ParaView (issue 5 "Export"). CSV headers carry the units.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/table_export.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string db = cDefaultDbFile, out, table;
  std::int64_t simulation = 0;
};

// Writes to --out (atomically: a reader never sees half a file) or stdout.
void emit(const ExportArgs& a, const std::string& text) {
  if (a.out.empty()) {
    std::cout << text;
    return;
  }
  const fs::path tmp = a.out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw InputError("--out", fmt::format("cannot write {}", a.out));
    f << text;
    if (!f.flush()) throw InputError("--out", fmt::format("write to {} failed", a.out));
  }
  fs::rename(tmp, a.out);
}

template <class Fn>
void export_csv(const ExportArgs& a, Fn&& body) {
  std::ostringstream s;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    body(conn, s);
  });
  emit(a, s.str());
}

void export_vtk(const ExportArgs& a) {
  db::SimulationRecord r;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    r = db::get_simulation(conn, a.simulation, false);
  });
  const fs::path from = fs::absolute(a.db).parent_path() / r.output_dir;
  std::vector<fs::path> files;
  std::error_code ec;
  if (!r.output_dir.empty() && fs::is_directory(from, ec)) {
    for (const auto& e : fs::directory_iterator(from))
      // XML frames with their ParaView collections (.vtp, .pvd) or legacy files (.vtk).
      if (const auto x = e.path().extension(); x == ".vtk" || x == ".vtp" || x == ".pvd") files.push_back(e.path());
  }
  if (files.empty()) {
    throw InputError("--simulation", fmt::format("simulation {} has no VTK files in {}; rerun its scene: rigtwin export "
                                                 "scene --db {} --simulation {} --out s.toml, then rigtwin sim run s.toml "
                                                 "--out DIR (run it from the database's folder)",
                                                 a.simulation, from.string(), a.db, a.simulation));
  }
  std::sort(files.begin(), files.end());
  const fs::path to = a.out.empty() ? fs::path(fmt::format("simulation-{}-vtk", a.simulation)) : fs::path(a.out);
  fs::create_directories(to);
  for (const auto& f : files) {
    fs::copy_file(f, to / f.filename(), fs::copy_options::overwrite_existing);
    std::cout << (to / f.filename()).string() << '\n';
  }
}

}  // namespace

void add_export_command(CLI::App& root) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = root.add_subcommand("export", "CSV of stored tables and series, scene text and VTK of simulations");
  cmd->require_subcommand(1);
  auto common = [&](CLI::App* c, const char* out_help) {
    add_db_option(c, a->db, "project SQLite file");
    c->add_option("--out", a->out, out_help);
  };
  auto* exps = cmd->add_subcommand("experiments", "experiments, one row per phase, with their Eq. 8 densities");
  common(exps, "CSV file (default: stdout)");
  exps->callback([a] { export_csv(*a, [](db::Connection& c, std::ostream& o) { db::export_experiments_csv(c, o); }); });
  auto* sims = cmd->add_subcommand("simulations", "simulations, one row per run: motion per axis and every result");
  common(sims, "CSV file (default: stdout)");
  sims->callback([a] { export_csv(*a, [](db::Connection& c, std::ostream& o) { db::export_simulations_csv(c, o); }); });
  auto* ser = cmd->add_subcommand("series", "one simulation's time series (t_s and one column per quantity)");
  common(ser, "CSV file (default: stdout)");
  ser->add_option("--simulation", a->simulation, "simulation id (see `rigtwin twin list`)")->required();
  ser->callback([a] {
    export_csv(*a, [&](db::Connection& c, std::ostream& o) { db::export_simulation_series_csv(c, a->simulation, o); });
  });
  auto* tab = cmd->add_subcommand("table", "any table of the file as CSV (column names carry the units)");
  common(tab, "CSV file (default: stdout)");
  tab->add_option("NAME", a->table, "table name (docs/schema.md)")->required();
  tab->callback([a] { export_csv(*a, [&](db::Connection& c, std::ostream& o) { db::export_table_csv(c, a->table, o); }); });
  auto* scene = cmd->add_subcommand("scene", "the scene text a simulation ran (TOML, for `rigtwin sim run`)");
  common(scene, "TOML file (default: stdout)");
  scene->add_option("--simulation", a->simulation, "simulation id")->required();
  scene->callback([a] {
    std::string text;
    with_db_errors([&] {
      auto conn = open_db_for_read(a->db);
      text = db::get_simulation(conn, a->simulation, false).scene_text;
    });
    emit(*a, text);
  });
  auto* vtk = cmd->add_subcommand("vtk", "copy a twin run's VTK files (particles, container) for ParaView");
  common(vtk, "folder (default: simulation-ID-vtk)");
  vtk->add_option("--simulation", a->simulation, "simulation id")->required();
  vtk->callback([a] { export_vtk(*a); });
}

}  // namespace rigtwin::app
