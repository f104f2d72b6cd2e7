// `rigtwin demo`: the main job on its embedded defaults. A short tour of the whole chain on one
// local SQLite file: the motor model (Eq. 2), the paper's rig seeded into the database, a powder
// and a container, the bundled demo readings entered as experiments (Eq. 8 densities with their
// uncertainty), sensor runs recorded from the virtual rig at the experiments' settings and from
// the bundled log, their vibration analysed (IEEE 1057 sine fits), and everything listed.
// Then the twin: one settled bed of the demo powder in the (scaled) demo container, twin runs of
// the three experiments that have sensor runs, a small amplitude x frequency sweep for the
// figures' lines, and report.html. Running it twice adds nothing: every step looks for what it
// made before (stored simulations are found by their content hash).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "demo_lab.hpp"
#include "rigtwin/record/recorder.hpp"
#include "db_cli.hpp"
#include "rigtwin/report/page_file.hpp"
#include "rigtwin/report/query.hpp"
#include "rigtwin/twin/batch.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "rigtwin/twin/vibration.hpp"
#include "twin_cli.hpp"
#include "version.hpp"
#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/model/motor.hpp"

namespace rigtwin::app {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string dir = "rigtwin-demo";
  std::string examples;  // folder holding experiments/ and logs/; found automatically if empty
  double record_s = 2.0;
  bool json = false;
  bool twin = true;
  int jobs = 2;
};

struct ChannelFit {
  std::string channel;
  daq::SineFitResult fit;
};

std::vector<ChannelFit> analyse_run(db::Connection& conn, std::int64_t run_id) {
  const db::SensorRunData run = db::load_sensor_run(conn, run_id);
  const std::vector<double> t = run.times_s();
  std::vector<ChannelFit> fits;
  for (std::size_t c = 0; c < run.info.channels.size(); ++c) {
    try {
      fits.push_back({run.info.channels[c], daq::estimate_vibration(t, run.channel_values_m(c)).fit});
    } catch (const InputError& e) {
      spdlog::warn("run {} channel {}: {}", run_id, run.info.channels[c], e.what());
    }
  }
  return fits;
}

struct DemoPlan {
  std::string label;
  std::string uri;
};

// Step 7: the prediction of each experiment with a sensor run (twin/experiment.hpp: replicas,
// strobe series, compaction-law fit, extrapolation to the experiment's vibration duration,
// container correction); step 8: a small sweep, the report's lines. All small on purpose so the
// whole demo stays within about 3 minutes on two cores: the bed at the 20-radii wall limit (806
// particles), one replica of 10 cycles per experiment (11 stroboscopic readings: 8, one above
// the fewest a compaction fit takes, left one law unidentified after an engine change moved the
// trajectories by round-off), the experiments `jobs` at a time, no stop rule (its two windows
// do not fit), the sweep 3 cycles capped at 0.15 s. An experiment whose series still identifies
// no law is reported without a prediction rather than ending the demo. The text says so: the
// predictions are "not converged", their u has no replica term.
constexpr int cDemoReplicas = 1;
constexpr double cDemoPredictionCycles = 10.0;

void run_demo_twins(const fs::path& db_file, const std::vector<DemoPlan>& plan,
                    const std::map<std::string, std::int64_t>& ids,
                    const std::map<std::int64_t, std::int64_t>& run_of_experiment, int jobs, std::ostringstream& text,
                    nlohmann::json& out) {
  TwinCliArgs size;
  size.particles = 600;
  size.cycles = 3.0;
  size.max_vibration_s = 0.15;
  size.settle_window_cycles = 0.0;  // 3 cycles leave no room for the stop rule's two windows
  const twin::TwinOptions o = make_twin_options(size);
  twin::TwinOptions po = o;
  po.cycles = cDemoPredictionCycles;
  po.max_vibration_s = 4.0;
  po.replicas = cDemoReplicas;
  const auto wall0 = std::chrono::steady_clock::now();
  const twin::TwinContext ctx = make_twin_context(db_file.string(), 1);
  twin::TwinBed bed_plan;
  twin::SettledBedHandle bed;
  std::vector<twin::TwinRunOutcome> outcomes;
  std::vector<twin::ExperimentTwin> twins;
  std::vector<std::pair<std::int64_t, std::string>> unpredicted;  // experiment, why
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file.string());
    const db::Powder powder = *db::find_powder(conn, demo::cPowder);
    const db::Container container = *db::find_container(conn, demo::cContainer);
    bed_plan = twin::plan_shared_bed(conn, ctx, powder, container, o);
    bed = twin::ensure_settled_bed(conn, ctx, powder, container, bed_plan, o);
    std::vector<std::int64_t> experiments;
    for (const auto& p : plan) {
      const std::int64_t id = ids.at(p.label);
      if (run_of_experiment.count(id) != 0) experiments.push_back(id);
    }
    // `jobs` experiments at a time, each in its own thread with its own connection (WAL and
    // BEGIN IMMEDIATE serialise the short writes, as a sweep's points); results in plan order.
    twins.resize(experiments.size());
    std::vector<std::exception_ptr> failed(experiments.size());
    std::atomic<std::size_t> next{0};
    ProgressLine predicting("demo predictions");
    std::mutex done_mutex;
    std::size_t done = 0;
    auto worker = [&] {
      for (std::size_t k = next++; k < experiments.size(); k = next++) {
        try {
          auto c = open_db_for_read(db_file.string());
          twin::PredictionRequest req;
          req.jobs = 1;
          twins[k] = twin::twin_experiment(c, ctx, experiments[k], po, req);
        } catch (...) {
          failed[k] = std::current_exception();
        }
        const std::lock_guard lock(done_mutex);
        ++done;
        predicting.update(static_cast<double>(done) / static_cast<double>(experiments.size()),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < std::max(1, std::min<int>(jobs, static_cast<int>(experiments.size()))); ++j) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
    // A series that identifies no law (TwinError of the stop rule) leaves that experiment without
    // a prediction, said in the text; anything else ends the demo as before.
    for (std::size_t k = 0; k < failed.size(); ++k) {
      if (!failed[k]) continue;
      try {
        std::rethrow_exception(failed[k]);
      } catch (const twin::TwinError& e) {
        if (e.subject() != twin::Subject::stop_rule) throw;
        unpredicted.emplace_back(experiments[k], e.message());
      }
    }
    std::vector<twin::ExperimentTwin> predicted;
    for (std::size_t k = 0; k < twins.size(); ++k) {
      if (!failed[k]) predicted.push_back(std::move(twins[k]));
    }
    twins = std::move(predicted);
    std::vector<twin::TwinRunRequest> requests;
    for (const double a_mm : {0.3, 0.525}) {
      for (const double f : {15.0, 30.0}) {
        twin::TwinRunRequest q;
        q.kind = db::SimulationKind::sweep;
        q.powder_id = powder.id;
        q.container_id = container.id;
        q.series_name = "demo sweep";
        q.axes = {{'x', a_mm * 1e-3, f, 0.0}, {'z', a_mm * 1e-3, f, 0.0}};
        requests.push_back(q);
      }
    }
    ProgressLine line("demo sweep");
    twin::BatchOptions batch;
    batch.jobs = jobs;
    batch.on_progress = [&](const twin::BatchProgress& p) { line.update(p.fraction, p.elapsed_s); };
    outcomes = twin::run_batch(conn, ctx, bed, o, requests, batch);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  int ran = 0, runs = 0;
  for (const auto& t : twins) {
    for (const auto& r : t.runs) {
      ++runs;
      ran += r.reused ? 0 : 1;
    }
  }
  for (const auto& o2 : outcomes) {
    ++runs;
    ran += o2.reused ? 0 : 1;
  }
  text << fmt::format("7. Twin: bed {} ({} particles, {}), {} runs ({} new, {} reused) in {:.0f} s\n",
                      bed.checkpoint_path, bed_plan.particle_count, bed.reused ? "reused" : "settled now", runs, ran,
                      runs - ran, wall);
  for (const auto& n : bed_plan.notes) text << "   " << n << '\n';
  text << fmt::format("   predictions: {} replica{} of {:g} cycles per experiment, no stop rule (a demonstration: "
                      "`rigtwin twin run` defaults to 3 replicas, up to 30 cycles settled by the stop rule)\n",
                      cDemoReplicas, cDemoReplicas == 1 ? "" : "s", cDemoPredictionCycles);
  out["twin"] = {{"settled_bed", bed.checkpoint_path}, {"particles", bed_plan.particle_count}, {"wall_s", wall},
                 {"runs_new", ran}, {"replicas", cDemoReplicas}, {"prediction_cycles", cDemoPredictionCycles},
                 {"predictions", nlohmann::json::array()}, {"runs", nlohmann::json::array()}};
  for (const auto& t : twins) {
    const db::PredictionRecord& p = t.prediction.record;
    const auto after = std::find_if(t.experiment.phases.begin(), t.experiment.phases.end(),
                                    [](const db::PhaseDensity& ph) { return ph.phase == "after"; });
    text << fmt::format("   experiment #{}: prediction {}: {}; measured {}\n", t.experiment.id, p.id,
                        twin::prediction_line(p),
                        after != t.experiment.phases.end()
                            ? fmt::format("{:.4f} ± {:.4f}", after->density.packing_density, after->density.standard_uncertainty)
                            : std::string("n/a"));
    nlohmann::json j = prediction_json(p, t.prediction.reused);
    j["experiment_id"] = t.experiment.id;
    out["twin"]["predictions"].push_back(j);
  }
  for (const auto& [id, why] : unpredicted) {
    text << fmt::format("   experiment #{}: no prediction: {}\n", id, why);
    out["twin"]["predictions"].push_back({{"experiment_id", id}, {"error", why}});
  }
  text << fmt::format("   {:>5} {:>10} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9} {:>7}\n", "sim", "sweep", "A (mm)",
                      "f (Hz)", "A", "B", "C", "bulk Eq.8", "wall s");
  for (const auto& oc : outcomes) {
    const auto& r = oc.record;
    auto v = [&](const char* k) {
      const auto x = r.result(k);
      return x ? fmt::format("{:.4f}", *x) : std::string("n/a");
    };
    const auto& m = r.motion.back();
    text << fmt::format("   {:>5} {:>10} {:>8.3f} {:>8.2f} {:>7} {:>7} {:>7} {:>9} {:>7.1f}\n", oc.simulation_id,
                        "sweep", m.amplitude_m * 1e3, m.frequency_hz, v("packing_density_a"), v("packing_density_b"),
                        v("packing_density_c"), v("packing_density_bulk_eq8"), r.wall_s);
    auto j = simulation_json(r, oc.reused);
    j.erase("physics");
    out["twin"]["runs"].push_back(j);
  }
  text << fmt::format("8. Sweep 'demo sweep': A = 0.3, 0.525 mm x f = 15, 30 Hz on x and z (the report's lines)\n");
}

void run_demo(const DemoArgs& a) {
  const fs::path examples = demo::find_examples(a.examples);
  fs::create_directories(a.dir);
  const fs::path db_file = fs::path(a.dir) / "rigtwin-demo.db";
  nlohmann::json out;
  std::ostringstream text;

  // 1. The motor model, Eq. 2: a 2880 r/min, 50 Hz vibration motor on an inverter at 30 Hz.
  const model::MotorModel motor{{2880.0, 50.0}, 0.0};
  const double f_vib = motor.excitation_frequency_hz(30.0);
  const double gamma = model::vibration_intensity(0.3e-3, f_vib);
  text << fmt::format("1. Motor (Eq. 2): 2880 r/min at 50 Hz, inverter 30 Hz -> {:.1f} r/min = {:.2f} rev/s;\n"
                      "   at A = 0.30 mm that is a vibration intensity (Eq. 17) of {:.3f}\n",
                      motor.speed_rpm(30.0), motor.speed_rev_s(30.0), gamma);
  out["motor"] = {{"rated_speed_rpm", 2880.0}, {"rated_frequency_hz", 50.0}, {"inverter_frequency_hz", 30.0},
                  {"speed_rpm", motor.speed_rpm(30.0)}, {"excitation_frequency_hz", f_vib},
                  {"amplitude_mm", 0.3}, {"vibration_intensity", gamma}};

  // 2-3. Experiments with their Eq. 8 densities.
  const auto readings = demo::load_readings(examples / demo::cReadings);
  int added = 0;
  std::map<std::string, std::int64_t> ids;
  with_db_errors([&] {
    auto conn = open_db_for_write(db_file.string());
    ids = demo::enter_experiments(conn, readings, added);
  });
  text << fmt::format("2. Database {}: rig '{}' (the paper's, with the demo's eccentric calibration), powder '{}', "
                      "container '{}'\n", db_file.string(), demo::cRig, demo::cPowder,
                      demo::cContainer);
  text << fmt::format("3. Experiments: {} demo readings from {}, {} added now ({} already there)\n", readings.size(),
                      (examples / demo::cReadings).string(), added, readings.size() - static_cast<std::size_t>(added));

  // 4. Sensor runs: the virtual rig at three of the experiments' settings, and the bundled log.
  std::vector<DemoPlan> plan;
  for (const auto& r : readings) {
    if (r.label != "ecc40-15hz" && r.label != "ecc40-25hz" && r.label != "ecc70-20hz") continue;
    const double a_mm = demo::amplitude_m(r.setting) * 1e3;
    plan.push_back({r.label, fmt::format("virtual:?channels=top.x,top.z&fx={0}&fz={0}&ax_mm={1:.6g}&az_mm={1:.6g}"
                                         "&noise_mm=0.002&rate_hz=2000&duration_s={2}&ramp_up_s=0.3&seed=7",
                                         r.inverter_hz, a_mm, a.record_s)});
  }
  std::map<std::int64_t, std::int64_t> run_of_experiment;
  std::int64_t replay_run = 0;
  const std::string replay_uri = "replay:" + (examples / demo::cBundledLog).string() + "?speed=max";
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file.string());
    for (const auto& s : db::list_sensor_runs(conn)) {
      if (s.status != db::RunStatus::complete) continue;
      if (s.experiment_id) run_of_experiment[*s.experiment_id] = s.run_id;
      if (s.source_uri == replay_uri) replay_run = s.run_id;
    }
  });
  int recorded = 0;
  auto record = [&](const std::string& uri, std::optional<std::int64_t> experiment) {
    record::RecordOptions o;
    o.source = uri;
    o.db = db_file.string();
    o.experiment_id = experiment;
    o.quiet = true;
    record::RecordResult r;
    with_db_errors([&] { r = record::record_run(o); }, {{o.db, "--dir"}});
    if (r.status != "complete") throw std::runtime_error(fmt::format("recording {} ended {}", uri, r.status));
    ++recorded;
    return r.run_id;
  };
  for (const auto& p : plan) {
    const std::int64_t exp_id = ids.at(p.label);
    if (run_of_experiment.count(exp_id) == 0) run_of_experiment[exp_id] = record(p.uri, exp_id);
  }
  if (replay_run == 0 && fs::exists(examples / demo::cBundledLog)) replay_run = record(replay_uri, std::nullopt);
  text << fmt::format("4. Sensor runs: {} recorded now (virtual rig at 3 settings, bundled log replayed)\n", recorded);

  // 5. Vibration analysis of each run, and the motor model's prediction beside it.
  text << "5. Vibration (IEEE 1057 four-parameter fit in the steady window):\n";
  text << fmt::format("   {:>5} {:>12} {:>8} {:>10} {:>13} {:>11} {:>9}\n", "run", "experiment", "channel",
                      "A (mm)", "f (Hz)", "phi (rad)", "Eq.2 (Hz)");
  out["sensor_runs"] = nlohmann::json::array();
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file.string());
    std::vector<std::pair<std::int64_t, std::string>> runs;
    for (const auto& p : plan) runs.emplace_back(run_of_experiment.at(ids.at(p.label)), p.label);
    if (replay_run != 0) runs.emplace_back(replay_run, "(log)");
    for (const auto& [run_id, label] : runs) {
      const double f_inv = label == "(log)" ? 30.0 : db::get_experiment(conn, ids.at(label)).inverter_frequency_hz[0];
      for (const auto& cf : analyse_run(conn, run_id)) {
        const double predicted = motor.excitation_frequency_hz(f_inv);
        text << fmt::format("   {:>5} {:>12} {:>8} {:>10.4f} {:>13.4f} {:>11.4f} {:>9.3f}\n", run_id, label, cf.channel,
                            cf.fit.amplitude_m * 1e3, cf.fit.frequency_hz, cf.fit.phase_rad, predicted);
        out["sensor_runs"].push_back({{"run_id", run_id}, {"experiment", label}, {"channel", cf.channel},
                                      {"amplitude_mm", cf.fit.amplitude_m * 1e3},
                                      {"amplitude_u_mm", cf.fit.amplitude_u_m * 1e3},
                                      {"frequency_hz", cf.fit.frequency_hz}, {"frequency_u_hz", cf.fit.frequency_u_hz},
                                      {"phase_rad", cf.fit.phase_rad}, {"motor_model_frequency_hz", predicted}});
      }
    }
  });

  // 6. The experiments as stored, with Eq. 8 before and after.
  text << "6. Experiments (Eq. 8 packing density +- standard uncertainty):\n";
  out["experiments"] = nlohmann::json::array();
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file.string());
    for (const auto& e : db::list_experiments(conn)) {
      if (e.note.rfind("demo:", 0) != 0) continue;
      nlohmann::json je{{"id", e.id}, {"label", e.note.substr(5)}, {"inverter_frequency_hz", e.inverter_frequency_hz[0]},
                        {"eccentric_setting", e.eccentric_setting[0]}};
      std::string line = fmt::format("   #{:<3} {:<12} {:>4.0f} Hz", e.id, e.note.substr(5), e.inverter_frequency_hz[0]);
      for (const auto& ph : e.phases) {
        line += fmt::format("  {} {:.4f} +- {:.4f}", ph.phase, ph.density.packing_density,
                            ph.density.standard_uncertainty);
        je[ph.phase + "_packing_density"] = ph.density.packing_density;
        je[ph.phase + "_standard_uncertainty"] = ph.density.standard_uncertainty;
      }
      text << line << '\n';
      out["experiments"].push_back(je);
    }
  });
  if (a.twin) run_demo_twins(db_file, plan, ids, run_of_experiment, a.jobs, text, out);
  const fs::path report = fs::path(a.dir) / "report.html";
  with_db_errors([&] {
    auto conn = open_db_for_read(db_file.string());
    const report::ReportData data =
        report::load_report_data(conn, {db_file.string(), code_version()}, report::ReportSelection{});
    report::write_report_file(data, report);
  }, {{report.string(), "--dir"}});
  text << fmt::format("9. Report: {} (open it in a browser; inline SVG, no network)\n", report.string());
  out["report"] = report.string();
  text << fmt::format("Everything is in {} (inspect with `rigtwin experiment list --db {}`, `rigtwin twin list --db "
                      "{}`); twin outputs (checkpoint, VTK, series.csv) under {}.\n",
                      db_file.string(), db_file.string(), db_file.string(), (fs::path(a.dir) / "twin").string());
  out["twin_dir"] = (fs::path(a.dir) / "twin").string();
  out["db"] = db_file.string();
  out["examples_dir"] = examples.string();
  out["experiments_added"] = added;
  out["runs_recorded"] = recorded;
  if (a.json) {
    print_json(out);
  } else {
    std::cout << text.str();
  }
}

}  // namespace

void add_demo_command(CLI::App& root) {
  auto args = std::make_shared<DemoArgs>();
  auto* cmd = root.add_subcommand("demo", "The main job on embedded defaults: motor model, Eq. 8 experiments, "
                                          "virtual-rig and replayed sensor runs, vibration analysis, in one SQLite file");
  cmd->add_option("--dir", args->dir, "folder for the demo database (created)")->capture_default_str();
  cmd->add_option("--examples", args->examples, "folder with experiments/ and logs/ (default: ./examples, else the installed share/rigtwin/examples, else the source tree's)");
  cmd->add_option("--record-s", args->record_s, "length of each virtual-rig recording (s)")->capture_default_str()
      ->check(CLI::Range(0.5, 60.0));
  cmd->add_flag("--json", args->json, "print a JSON summary");
  cmd->add_flag("!--no-twin", args->twin, "skip the twin runs (report without simulations)");
  cmd->add_option("--jobs", args->jobs, "twin runs at once")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->callback([args] { run_demo(*args); });
}

}  // namespace rigtwin::app
