// `rigtwin twin run`: the digital twin of one stored experiment (issue 5 "Twin runs"): the
// experiment's powder and container, scaled (twin/scene.hpp), settled once per powder and
// container (checkpoint reused), vibrated with the measured A, f, phi of the carrying table
// (Eq. 15), measured at A, B, C and by Eq. 8, and stored beside the experiment.
// `rigtwin twin list`: the stored simulations.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <algorithm>
#include <iostream>
#include <thread>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/model/error.hpp"
#include "twin_cli.hpp"
#include "rigtwin/twin/drive.hpp"
#include "rigtwin/twin/experiment.hpp"

namespace rigtwin::app {

namespace {

struct TwinArgs {
  std::string db = cDefaultDbFile;
  std::int64_t experiment = 0;
  int threads = 1;
  int replicas = 3;
  int jobs = 0;  // 0: all replicas up to twice the cores, else one per core
  std::string duration_s;
  bool json = false;
  TwinCliArgs size;
  std::string kind, series;
  std::string calibration = "active";
};

void run_twin_command(const TwinArgs& a) {
  if (a.experiment <= 0) throw InputError("--experiment", "give the experiment id (see `rigtwin experiment list`)");
  if (a.replicas < 1) {
    throw InputError("--replicas", fmt::format("a prediction needs at least 1 replica (3 or more for an error bar "
                                               "from the beds' scatter), got {}",
                                               a.replicas));
  }
  twin::TwinOptions o = make_twin_options(a.size);
  o.replicas = a.replicas;
  const twin::TwinContext ctx = make_twin_context(a.db, a.threads);
  twin::PredictionRequest req;
  if (!a.duration_s.empty()) req.duration_s = require_positive(parse_number(a.duration_s, "--duration-s"), "--duration-s");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Default: every replica at once while they are at most twice the cores (each of a similar
  // length, so the cores share them and they end together: 3 on 2 cores take 1.5 runs' time
  // rather than 2), else one per core.
  const int slots = std::max(1, cores / std::max(1, a.threads));
  req.jobs = a.jobs > 0 ? a.jobs : (a.replicas <= 2 * slots ? a.replicas : slots);
  ProgressLine line(fmt::format("twin of experiment {} ({} replicas, {} at once)", a.experiment, a.replicas, req.jobs));
  req.on_progress = [&](double f, double e) { line.update(f, e); };
  twin::ExperimentTwin t;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);  // writable where the file allows (read-only: the store fails)
    // The experiment's powder's calibration (a missing experiment is twin_experiment's error).
    std::optional<db::Experiment> e;
    try {
      e = db::get_experiment(conn, a.experiment);
    } catch (const InputError&) {
    }
    if (e) {
      if (const auto powder = db::find_powder(conn, std::to_string(e->powder_id))) {
        const std::string used = apply_calibration(conn, *powder, a.calibration, o);
        if (!used.empty()) spdlog::info("contact parameters from {}", used);
      }
    }
    t = twin::twin_experiment(conn, ctx, a.experiment, o, req);
  }, twin_flag_names());
  const db::PredictionRecord& p = t.prediction.record;
  if (a.json) {
    nlohmann::json j = simulation_json(t.run.record, t.run.reused);
    j["experiment_id"] = a.experiment;
    j["sensor_run_id"] = t.sensor_run_id;
    j["settled_bed"] = {{"checkpoint", t.bed.checkpoint_path}, {"reused", t.bed.reused},
                        {"simulation_id", t.bed.settle_simulation_id}};
    j["drive"] = twin::to_string(o.drive);
    j["calibration_id"] = o.calibration_id > 0 ? nlohmann::json(o.calibration_id) : nlohmann::json();
    j["limitations"] = twin::twin_limitations(t.bed.bed, o.drive);
    j["prediction"] = prediction_json(p, t.prediction.reused);
    j["prediction"]["drive"] = twin::to_string(o.drive);
    nlohmann::json reps = nlohmann::json::array();
    for (std::size_t k = 0; k < t.runs.size(); ++k) {
      nlohmann::json r = simulation_json(t.runs[k].record, t.runs[k].reused);
      r["replica"] = k;
      r["settled_bed"] = t.beds[k].checkpoint_path;
      reps.push_back(r);
    }
    j["replica_runs"] = reps;
    print_json(j);
  } else {
    std::cout << fmt::format("experiment {} (powder '{}', container '{}'), sensor run {}; {} settled bed{} ({} reused)\n",
                             a.experiment, t.powder.name, t.container.name, t.sensor_run_id, t.beds.size(),
                             t.beds.size() == 1 ? "" : "s",
                             std::count_if(t.beds.begin(), t.beds.end(), [](const auto& b) { return b.reused; }));
    for (std::size_t k = 0; k < t.runs.size(); ++k) {
      std::cout << fmt::format("replica {}: ", k) << simulation_text(t.runs[k].record, t.runs[k].reused);
    }
    std::cout << fmt::format("prediction {}{}{}: {}\n", p.id, t.prediction.reused ? " (reused)" : "",
                             o.drive == twin::Drive::series ? " (series drive: the measured displacement)" : "",
                             twin::prediction_line(p));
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
  add_db_option(run, a->db, "project SQLite file");
  run->add_option("--experiment", a->experiment, "experiment id")->required();
  run->add_option("--threads", a->threads, "OpenMP threads of each DEM run")->capture_default_str()->check(CLI::Range(1, 256));
  run->add_option("--replicas", a->replicas, "independent beds (insertion seeds); the prediction is their mean ± "
                                             "standard error with the extrapolation's u")
      ->capture_default_str();
  run->add_option("--jobs", a->jobs, "replicas run at once (default: all of them up to twice the cores, else one per core)")->check(CLI::Range(1, 256));
  run->add_option("--duration-s", a->duration_s, "vibration duration to extrapolate to (s); default: the "
                                                 "experiment's stored one");
  add_twin_size_options(run, a->size);
  add_twin_drive_option(run, a->size);
  add_calibration_option(run, a->calibration);
  run->add_flag("--json", a->json, "print JSON (keys carry units)");
  run->callback([a] { run_twin_command(*a); });
  auto* list = cmd->add_subcommand("list", "stored simulations (twins, sweep points, settled beds)");
  add_db_option(list, a->db, "project SQLite file");
  list->add_option("--experiment", a->experiment, "only those of this experiment");
  list->add_option("--kind", a->kind, "settle|twin|sweep");
  list->add_option("--series", a->series, "only this sweep");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] { list_command(*a); });
}

}  // namespace rigtwin::app
