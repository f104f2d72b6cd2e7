// `rigtwin export`: CSV of any stored table or of a simulation's time series, the scene text of
// a simulation (to rerun it with `rigtwin sim run`), and the VTK files of a twin run for
// ParaView (issue 5 "Export"), and one HDF5 file of it all (issue 18). CSV headers carry the units.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "output_file.hpp"
#include "rigtwin/db/hdf5_export.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/table_export.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::app {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string db = cDefaultDbFile, out, table;
  std::int64_t simulation = 0;
  std::string experiments, runs, simulations;  // hdf5: id lists, empty = all
  bool force = false, json = false;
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

/// "3,5 7" -> {3, 5, 7}; nullopt when the flag was not given (everything of that kind).
std::optional<std::vector<std::int64_t>> id_list(const std::string& text, const char* flag) {
  if (text.empty()) return std::nullopt;
  std::vector<std::int64_t> ids;
  for (const auto& t : split_names(text)) {
    const auto id = model::parse_integer(t);
    if (!id || *id < 1) throw InputError(flag, fmt::format("expected ids (positive integers) like 1,2,5, got '{}'", t));
    ids.push_back(*id);
  }
  return ids;
}

void export_hdf5(const ExportArgs& a) {
  db::Hdf5Selection sel;
  sel.experiments = id_list(a.experiments, "--experiments");
  sel.sensor_runs = id_list(a.runs, "--runs");
  sel.simulations = id_list(a.simulations, "--simulations");
  OutputFile file(a.out, a.force);  // HDF5 writes the temporary; renamed only when it is complete
  db::Hdf5ExportSummary s;
  with_db_errors(
      [&] {
        auto conn = open_db_for_read(a.db);
        s = db::export_hdf5(conn, file.temp_path(), sel);
      },
      {{"experiment", "--experiments"}, {"--run", "--runs"}, {"--simulation", "--simulations"}, {"hdf5", "--out"}});
  file.commit();
  if (a.json) {
    print_json({{"out", a.out}, {"experiments", s.experiments}, {"sensor_runs", s.sensor_runs},
                {"simulations", s.simulations}, {"rigtwin_hdf5_version", db::kHdf5FormatVersion}});
  } else {
    std::cout << fmt::format("{} experiments, {} sensor runs, {} simulations to {}\n", s.experiments, s.sensor_runs,
                             s.simulations, a.out);
  }
}

}  // namespace

void add_export_command(CLI::App& root) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = root.add_subcommand("export", "CSV of stored tables and series, scene text and VTK of simulations, HDF5 of it all");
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
  auto* h5 = cmd->add_subcommand("hdf5", "experiments, sensor runs and simulations in one HDF5 file, units as "
                                         "attributes (docs/hdf5.md), for Python and Matlab");
  add_db_option(h5, a->db, "project SQLite file");
  h5->add_option("--out", a->out, "HDF5 file to write (.h5)")->required();
  h5->add_flag("--force", a->force, "overwrite --out if it exists");
  h5->add_option("--experiments", a->experiments, "comma-separated experiment ids (default: all)")->type_name("LIST");
  h5->add_option("--runs", a->runs, "comma-separated sensor run ids (default: all)")->type_name("LIST");
  h5->add_option("--simulations", a->simulations, "comma-separated simulation ids (default: all)")->type_name("LIST");
  h5->add_flag("--json", a->json, "print the summary as JSON");
  h5->callback([a] { export_hdf5(*a); });
}

}  // namespace rigtwin::app
