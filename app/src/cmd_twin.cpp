// `rigtwin twin run`: the digital twin of one stored experiment (issue 5 "Twin runs"): the
// experiment's powder and container, scaled (twin/scene.hpp), settled once per powder and
// container (checkpoint reused), vibrated with the measured A, f, phi of the carrying table
// (Eq. 15), measured at A, B, C and by Eq. 8, and stored beside the experiment.
// `rigtwin twin list`: the stored simulations.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/model/error.hpp"
#include "twin_cli.hpp"
#include "rigtwin/twin/experiment.hpp"

namespace rigtwin::app {

namespace {

struct TwinArgs {
  std::string db = cDefaultDbFile;
  std::int64_t experiment = 0;
  int threads = 1;
  bool json = false;
  TwinCliArgs size;
  std::string kind, series;
};

void run_twin_command(const TwinArgs& a) {
  if (a.experiment <= 0) throw InputError("--experiment", "give the experiment id (see `rigtwin experiment list`)");
  const twin::TwinOptions o = make_twin_options(a.size);
  const twin::TwinContext ctx = make_twin_context(a.db, a.threads);
  ProgressLine line(fmt::format("twin of experiment {}", a.experiment));
  twin::ExperimentTwin t;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);  // writable where the file allows (read-only: the store fails)
    t = twin::twin_experiment(conn, ctx, a.experiment, o, [&](double f, double e) { line.update(f, e); });
  }, twin_flag_names());
  if (a.json) {
    nlohmann::json j = simulation_json(t.run.record, t.run.reused);
    j["experiment_id"] = a.experiment;
    j["sensor_run_id"] = t.sensor_run_id;
    j["settled_bed"] = {{"checkpoint", t.bed.checkpoint_path}, {"reused", t.bed.reused},
                        {"simulation_id", t.bed.settle_simulation_id}};
    j["limitations"] = twin::twin_limitations(t.bed.bed);
    print_json(j);
  } else {
    std::cout << fmt::format("experiment {} (powder '{}', container '{}'), sensor run {}; settled bed {} ({})\n",
                             a.experiment, t.powder.name, t.container.name, t.sensor_run_id, t.bed.checkpoint_path,
                             t.bed.reused ? "reused" : "new");
    std::cout << simulation_text(t.run.record, t.run.reused);
  }
}

void list_command(const TwinArgs& a) {
  std::vector<db::SimulationRecord> sims;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    db::SimulationFilter f;
    if (a.experiment > 0) f.experiment_id = a.experiment;
    if (!a.kind.empty()) f.kind = db::simulation_kind_from_string(a.kind);
    if (!a.series.empty()) f.series_name = a.series;
    sims = db::list_simulations(conn, f);
  });
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& s : sims) j.push_back(simulation_json(s, false));
    print_json(j);
    return;
  }
  for (const auto& s : sims) std::cout << simulation_text(s, false);
  if (sims.empty()) std::cout << "no simulations stored\n";
}

}  // namespace

void add_twin_command(CLI::App& root) {
  auto a = std::make_shared<TwinArgs>();
  auto* cmd = root.add_subcommand("twin", "the digital twin: DEM runs fed with an experiment's measured vibration");
  cmd->require_subcommand(1);
  auto* run = cmd->add_subcommand("run", "twin of one experiment: settle (once per powder and container), vibrate "
                                         "with the measured A, f, phi, store beside the experiment");
  run->add_option("--db", a->db, "project SQLite file")->capture_default_str();
  run->add_option("--experiment", a->experiment, "experiment id")->required();
  run->add_option("--threads", a->threads, "OpenMP threads of the DEM run")->capture_default_str()->check(CLI::Range(1, 256));
  add_twin_size_options(run, a->size);
  run->add_flag("--json", a->json, "print JSON (keys carry units)");
  run->callback([a] { run_twin_command(*a); });
  auto* list = cmd->add_subcommand("list", "stored simulations (twins, sweep points, settled beds)");
  list->add_option("--db", a->db, "project SQLite file")->capture_default_str();
  list->add_option("--experiment", a->experiment, "only those of this experiment");
  list->add_option("--kind", a->kind, "settle|twin|sweep");
  list->add_option("--series", a->series, "only this sweep");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { list_command(*a); });
}

}  // namespace rigtwin::app
