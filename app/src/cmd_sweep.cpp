// `rigtwin sweep`: the paper's parameter grids (Fig. 7 / 8: 5-35 Hz in steps of 5 at several
// amplitudes) as twin runs of one powder in one container: one settled bed, then every
// (amplitude, frequency) point vibrated on the chosen axes, `--jobs` points at a time (threads,
// each DEM run single-threaded), each stored as its own simulation when it completes. Points
// already stored (same content hash) are skipped, so a killed sweep resumes where it stopped.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <tuple>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "twin_cli.hpp"
#include "rigtwin/twin/batch.hpp"

namespace rigtwin::app {
namespace {

struct SweepArgs {
  std::string db = cDefaultDbFile, powder, container, amplitudes_mm, frequencies_hz, axes = "xz", name;
  std::string fill_height_mm, initial_density;
  int jobs = 1;
  bool json = false;
  TwinCliArgs size;
  std::string calibration = "active";
};

struct Point {
  double amplitude_m = 0.0, frequency_hz = 0.0;
  twin::TwinRunOutcome outcome;
};

// The bed the sweep vibrates: the shared bed of the powder in the container, unless both
// --fill-height-mm and --initial-density are given.
std::optional<twin::BedFill> explicit_fill(const SweepArgs& a) {
  if (a.fill_height_mm.empty() && a.initial_density.empty()) return std::nullopt;
  if (a.fill_height_mm.empty() || a.initial_density.empty())
    throw InputError(a.fill_height_mm.empty() ? "--fill-height-mm" : "--initial-density",
                     "give both --fill-height-mm and --initial-density, or neither (then the experiments' bed)");
  const double h = require_positive(parse_number(a.fill_height_mm, "--fill-height-mm"), "--fill-height-mm") * 1e-3;
  const double rho = require_positive(parse_number(a.initial_density, "--initial-density"), "--initial-density");
  if (rho >= 0.75) throw InputError("--initial-density", "must be a packing fraction < 0.75");
  return twin::BedFill{h, rho};
}

void run_sweep(const SweepArgs& a) {
  const std::vector<double> amps_mm = parse_number_list(a.amplitudes_mm, "--amplitudes-mm");
  const std::vector<double> freqs = parse_number_list(a.frequencies_hz, "--frequencies-hz");
  if (amps_mm.empty()) throw InputError("--amplitudes-mm", "give at least one amplitude");
  if (freqs.empty()) throw InputError("--frequencies-hz", "give at least one frequency");
  for (double v : amps_mm) require_positive(v, "--amplitudes-mm");
  for (double v : freqs) require_positive(v, "--frequencies-hz");
  const std::string axes = parse_axes(a.axes);
  twin::TwinOptions o = make_twin_options(a.size);
  const twin::TwinContext ctx = make_twin_context(a.db, 1);
  FlagNames flags = twin_flag_names();
  flags.emplace_back("fill", "--fill-height-mm");
  db::Powder powder;
  db::Container container;
  std::string series, calibration_used;
  std::vector<Point> points;
  std::vector<twin::TwinRunOutcome> outcomes;
  twin::SettledBedHandle bed;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);  // writable where the file allows
    std::tie(powder, container) = find_powder_and_container(conn, a.powder, a.container);
    calibration_used = apply_calibration(conn, powder, a.calibration, o);
    if (!calibration_used.empty()) spdlog::info("contact parameters from {}", calibration_used);
    const twin::TwinBed plan = twin::plan_shared_bed(conn, ctx, powder, container, o, explicit_fill(a));
    series = a.name.empty() ? fmt::format("sweep {} in {}", powder.name, container.name) : a.name;
    bed = twin::ensure_settled_bed(conn, ctx, powder, container, plan, o);

    std::vector<twin::TwinRunRequest> requests;
    for (const double am : amps_mm) {
      for (const double f : freqs) {
        Point pt;
        pt.amplitude_m = am * 1e-3;
        pt.frequency_hz = f;
        twin::TwinRunRequest q;
        q.kind = db::SimulationKind::sweep;
        q.powder_id = powder.id;
        q.container_id = container.id;
        q.series_name = series;
        for (const char ax : axes) q.axes.push_back({ax, pt.amplitude_m, f, 0.0});
        requests.push_back(std::move(q));
        points.push_back(pt);
      }
    }
    ProgressLine line(fmt::format("sweep '{}'", series));
    twin::BatchOptions batch;
    batch.jobs = a.jobs;
    bool announced = false;
    batch.on_progress = [&](const twin::BatchProgress& progress) {
      if (!announced) {
        announced = true;
        spdlog::info("sweep '{}': {} points, {} already stored, {} to run on {} job(s)", series, progress.total, progress.stored,
                     progress.total - progress.stored, a.jobs);
      }
      line.update(progress.fraction, progress.elapsed_s, fmt::format("{}/{} points done", progress.stored + progress.finished, progress.total));
    };
    batch.on_stored = [&](std::size_t i, const twin::TwinRunOutcome& out) {
      spdlog::info("sweep point A {:.3f} mm, f {:.1f} Hz: simulation {}, bulk (Eq. 8) {:.4f}",
                   points[i].amplitude_m * 1e3, points[i].frequency_hz, out.simulation_id,
                   out.record.result("packing_density_bulk_eq8").value_or(std::nan("")));
    };
    outcomes = twin::run_batch(conn, ctx, bed, o, requests, batch);
  }, flags);
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].outcome = outcomes[i];
    skipped += outcomes[i].reused ? 1 : 0;
  }

  if (a.json) {
    nlohmann::json j{{"series_name", series}, {"powder", powder.name}, {"container", container.name},
                     {"axes", axes}, {"points_total", points.size()}, {"points_skipped", skipped},
                     {"settled_bed", bed.checkpoint_path},
                     {"calibration_id", o.calibration_id > 0 ? nlohmann::json(o.calibration_id) : nlohmann::json()}};
    nlohmann::json arr = nlohmann::json::array();
    for (const Point& pt : points) {
      auto s = simulation_json(pt.outcome.record, pt.outcome.reused);
      s.erase("physics");
      s["amplitude_mm"] = pt.amplitude_m * 1e3;
      s["frequency_hz"] = pt.frequency_hz;
      s["vibration_intensity"] = model::vibration_intensity(pt.amplitude_m, pt.frequency_hz);
      arr.push_back(std::move(s));
    }
    j["points"] = std::move(arr);
    print_json(j);
    return;
  }
  std::cout << fmt::format("sweep '{}': {} points ({} reused), axes {}, settled bed {}\n", series, points.size(), skipped,
                           axes, bed.checkpoint_path);
  std::cout << "contact parameters: " << (calibration_used.empty() ? std::string("the material's own (no calibration)")
                                                                   : calibration_used) << "\n";
  std::cout << fmt::format("{:>6} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9} {:>8}\n", "A_mm", "f_hz", "gamma", "A", "B", "C",
                           "bulk_eq8", "sim_id");
  for (const Point& pt : points) {
    auto v = [&](const char* k) {
      const auto x = pt.outcome.record.result(k);
      return x ? fmt::format("{:.4f}", *x) : std::string("n/a");
    };
    std::cout << fmt::format("{:>6.3f} {:>8.2f} {:>8.3f} {:>7} {:>7} {:>7} {:>9} {:>8}\n", pt.amplitude_m * 1e3,
                             pt.frequency_hz, model::vibration_intensity(pt.amplitude_m, pt.frequency_hz),
                             v("packing_density_a"), v("packing_density_b"), v("packing_density_c"),
                             v("packing_density_bulk_eq8"), pt.outcome.simulation_id);
  }
}

}  // namespace

void add_sweep_command(CLI::App& root) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = root.add_subcommand("sweep", "twin runs over an amplitude x frequency grid (the paper's Fig. 7/8), "
                                           "parallel and resumable; each point a stored simulation");
  add_db_option(cmd, a->db, "project SQLite file");
  cmd->add_option("--powder", a->powder, "powder name or id")->required();
  cmd->add_option("--container", a->container, "container name or id")->required();
  cmd->add_option("--amplitudes-mm", a->amplitudes_mm, "amplitudes A (mm), e.g. 0.3,0.5")->required();
  cmd->add_option("--frequencies-hz", a->frequencies_hz, "frequencies f (Hz), e.g. 5,10,15,20,25,30,35")->required();
  cmd->add_option("--axes", a->axes, "axes that vibrate with A and f (the paper's 2-D: xz)")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "points run at once (threads, each DEM run single-threaded)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--name", a->name, "sweep (series) name (default 'sweep POWDER in CONTAINER')");
  cmd->add_option("--fill-height-mm", a->fill_height_mm, "bed height before vibration (default: the experiments')");
  cmd->add_option("--initial-density", a->initial_density, "Eq. 8 density before vibration (default: the experiments')");
  add_twin_size_options(cmd, a->size);
  add_calibration_option(cmd, a->calibration);
  cmd->add_flag("--json", a->json, "print JSON (keys carry units)");
  cmd->callback([a] { run_sweep(*a); });
}

}  // namespace rigtwin::app
