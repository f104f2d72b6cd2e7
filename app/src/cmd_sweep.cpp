// `rigtwin sweep`: the paper's parameter grids (Fig. 7 / 8: 5-35 Hz in steps of 5 at several
// amplitudes) as twin runs of one powder in one container: one settled bed, then every
// (amplitude, frequency) point vibrated on the chosen axes, `--jobs` points at a time (threads,
// each DEM run single-threaded), each stored as its own simulation when it completes. Points
// already stored (same content hash) are skipped, so a killed sweep resumes where it stopped.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <iostream>
#include <mutex>
#include <thread>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "twin_cli.hpp"
#include "twin_run.hpp"

namespace rigtwin::app {
namespace {

struct SweepArgs {
  std::string db = cDefaultDbFile, powder, container, amplitudes_mm, frequencies_hz, axes = "xz", name;
  std::string fill_height_mm, initial_density;
  int jobs = 1;
  bool json = false;
  TwinCliArgs size;
};

struct Point {
  double amplitude_m = 0.0, frequency_hz = 0.0;
  TwinRunRequest request;
  std::string hash;
  TwinRunOutcome outcome;
  bool done = false;
};

// The bed the sweep vibrates: the shared bed of the powder in the container, unless both
// --fill-height-mm and --initial-density are given.
std::optional<std::pair<double, double>> explicit_fill(const SweepArgs& a) {
  if (a.fill_height_mm.empty() && a.initial_density.empty()) return std::nullopt;
  if (a.fill_height_mm.empty() || a.initial_density.empty())
    throw InputError(a.fill_height_mm.empty() ? "--fill-height-mm" : "--initial-density",
                     "give both --fill-height-mm and --initial-density, or neither (then the experiments' bed)");
  const double h = require_positive(parse_number(a.fill_height_mm, "--fill-height-mm"), "--fill-height-mm") * 1e-3;
  const double rho = require_positive(parse_number(a.initial_density, "--initial-density"), "--initial-density");
  if (rho >= 0.75) throw InputError("--initial-density", "must be a packing fraction < 0.75");
  return std::make_pair(h, rho);
}

void run_sweep(const SweepArgs& a) {
  const std::vector<double> amps_mm = parse_number_list(a.amplitudes_mm, "--amplitudes-mm");
  const std::vector<double> freqs = parse_number_list(a.frequencies_hz, "--frequencies-hz");
  if (amps_mm.empty()) throw InputError("--amplitudes-mm", "give at least one amplitude");
  if (freqs.empty()) throw InputError("--frequencies-hz", "give at least one frequency");
  for (double v : amps_mm) require_positive(v, "--amplitudes-mm");
  for (double v : freqs) require_positive(v, "--frequencies-hz");
  std::string axes;
  for (const char c : a.axes) {
    if (c != 'x' && c != 'y' && c != 'z') throw InputError("--axes", fmt::format("expected x, y, z letters, got '{}'", a.axes));
    if (axes.find(c) == std::string::npos) axes += c;
  }
  if (axes.empty()) throw InputError("--axes", "give at least one axis");
  const TwinOptions o = make_twin_options(a.size);
  const TwinContext ctx = make_twin_context(a.db, 1);
  db::Powder powder;
  db::Container container;
  TwinBed plan;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto p = db::find_powder(conn, a.powder);
    if (!p) throw InputError("--powder", fmt::format("powder '{}' not found (see `rigtwin powder list`)", a.powder));
    const auto c = db::find_container(conn, a.container);
    if (!c) throw InputError("--container", fmt::format("container '{}' not found (see `rigtwin container list`)", a.container));
    powder = *p;
    container = *c;
    plan = plan_shared_bed(conn, ctx, powder, container, o, explicit_fill(a));
  });
  const std::string series = a.name.empty() ? fmt::format("sweep {} in {}", powder.name, container.name) : a.name;
  const SettledBedHandle bed = ensure_settled_bed(ctx, powder, container, plan, o);

  std::vector<Point> points;
  for (const double am : amps_mm) {
    for (const double f : freqs) {
      Point pt;
      pt.amplitude_m = am * 1e-3;
      pt.frequency_hz = f;
      pt.request.kind = db::SimulationKind::sweep;
      pt.request.powder_id = powder.id;
      pt.request.container_id = container.id;
      pt.request.series_name = series;
      for (const char ax : axes) pt.request.axes.push_back({ax, pt.amplitude_m, f, 0.0});
      pt.hash = twin_run_hash(ctx, bed, o, pt.request);
      points.push_back(std::move(pt));
    }
  }
  std::size_t skipped = 0;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    for (Point& pt : points) {
      if (const auto id = db::find_simulation_by_hash(conn, pt.hash)) {
        pt.outcome = {*id, true, db::get_simulation(conn, *id, false)};
        pt.done = true;
        ++skipped;
      }
    }
  });
  const std::size_t todo = points.size() - skipped;
  spdlog::info("sweep '{}': {} points, {} already stored, {} to run on {} job(s)", series, points.size(), skipped, todo,
               a.jobs);

  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].done) queue.push_back(i);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::vector<double> fraction(points.size(), 0.0);
  std::exception_ptr first_error;
  ProgressLine line(fmt::format("sweep '{}'", series));
  const auto wall0 = std::chrono::steady_clock::now();
  auto report = [&] {
    double sum = 0.0;
    std::size_t finished = 0;
    for (const std::size_t i : queue) {
      sum += fraction[i];
      finished += fraction[i] >= 1.0 ? 1 : 0;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    line.update(queue.empty() ? 1.0 : sum / static_cast<double>(queue.size()), elapsed,
                fmt::format("{}/{} points done", finished + skipped, points.size()));
  };
  auto worker = [&] {
    for (std::size_t k = next++; k < queue.size(); k = next++) {
      Point& pt = points[queue[k]];
      try {
        pt.outcome = run_twin(ctx, bed, o, pt.request, [&](double f, double) {
          const std::lock_guard lock(mutex);
          fraction[queue[k]] = std::min(f, 0.999);
          report();
        });
        const std::lock_guard lock(mutex);
        fraction[queue[k]] = 1.0;
        pt.done = true;
        spdlog::info("sweep point A {:.3f} mm, f {:.1f} Hz: simulation {}, bulk (Eq. 8) {:.4f}", pt.amplitude_m * 1e3,
                     pt.frequency_hz, pt.outcome.simulation_id,
                     pt.outcome.record.result("packing_density_bulk_eq8").value_or(std::nan("")));
        report();
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!first_error) first_error = std::current_exception();
        next = queue.size();  // stop handing out points; finished ones stay stored
      }
    }
  };
  std::vector<std::thread> pool;
  const int jobs = std::max(1, std::min<int>(a.jobs, static_cast<int>(std::max<std::size_t>(1, queue.size()))));
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);

  if (a.json) {
    nlohmann::json j{{"series_name", series}, {"powder", powder.name}, {"container", container.name},
                     {"axes", axes}, {"points_total", points.size()}, {"points_skipped", skipped},
                     {"settled_bed", bed.checkpoint_path}};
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
  cmd->add_option("--db", a->db, "project SQLite file")->capture_default_str();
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
  cmd->add_flag("--json", a->json, "print JSON (keys carry units)");
  cmd->callback([a] { run_sweep(*a); });
}

}  // namespace rigtwin::app
