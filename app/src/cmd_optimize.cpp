// `rigtwin optimize`: the vibration (A, f) that the (calibrated) twin predicts packs a powder
// densest (issue 15; the paper's aim, Sec. 4): Bayesian optimisation (twin/bayes_opt.hpp) over the
// box of amplitudes and frequencies, each evaluation a twin run on the powder's settled bed with
// its prediction (value ± u) at the vibration duration from `--replicas` beds
// (twin/point_prediction.hpp). Runs are
// proposed `--jobs` at a time (one round of the design per batch) and stored as they complete;
// the design is deterministic, so a killed optimisation run again reuses every stored run.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/twin/bayes_opt.hpp"
#include "rigtwin/twin/point_prediction.hpp"
#include "twin_cli.hpp"

namespace rigtwin::app {
namespace {

struct OptimizeArgs {
  std::string db = cDefaultDbFile, powder, container, amplitudes_mm, frequencies_hz, axes = "xz", rig;
  double duration_s = 30.0;
  int budget = 17, jobs = 1, initial = 0, explore_every = 0, replicas = 2;
  std::uint64_t design_seed = 1;
  std::string calibration = "active";
  bool json = false;
  TwinCliArgs size;
};

struct Evaluated {
  double amplitude_m = 0.0, frequency_hz = 0.0;
  twin::PointPrediction p;
};

/// The rig whose limits bound the box: --rig, else the rig of the newest experiment of this
/// powder in this container; none when neither names one.
std::optional<db::Rig> rig_for(db::Connection& conn, const OptimizeArgs& a, const db::Powder& p, const db::Container& c) {
  if (!a.rig.empty()) {
    auto r = db::find_rig(conn, a.rig);
    if (!r) throw InputError("--rig", fmt::format("rig '{}' not found", a.rig));
    return r;
  }
  std::optional<std::string> name;
  for (const db::Experiment& e : db::list_experiments(conn)) {
    if (e.powder_id == p.id && e.container_id == c.id) name = e.rig_name;
  }
  return name ? db::find_rig(conn, *name) : std::nullopt;
}

/// Refuses a box beyond what the rig records it can do: the motors' nameplate speed (the
/// vibration frequency is the eccentric's rotation rate, Eq. 2 at the rated supply frequency)
/// and the eccentric calibration's amplitude range, on the moving axes.
void check_rig_box(const db::Rig& rig, const std::string& axes, double a_lo_m, double a_hi_m, double f_hi_hz) {
  for (const char ax : axes) {
    for (const db::RigMotor& m : rig.motors) {
      if (m.axis != ax) continue;
      const double f_max = m.rated_speed_rpm / 60.0;
      if (f_hi_hz > f_max * (1.0 + 1e-9)) {
        throw InputError("--frequencies-hz", fmt::format("up to {:g} Hz is beyond rig '{}': its {} motor turns at most "
                                                         "{:g} r/min ({:g} Hz at its rated {:g} Hz supply)",
                                                         f_hi_hz, rig.name, ax, m.rated_speed_rpm, f_max,
                                                         m.rated_frequency_hz));
      }
    }
    double lo = INFINITY, hi = -INFINITY;
    for (const db::CalibrationPoint& cp : rig.calibration) {
      if (cp.axis != ax) continue;
      lo = std::min(lo, cp.amplitude_m);
      hi = std::max(hi, cp.amplitude_m);
    }
    if (std::isfinite(lo) && (a_lo_m < lo * (1.0 - 1e-9) || a_hi_m > hi * (1.0 + 1e-9))) {
      throw InputError("--amplitudes-mm", fmt::format("{:g}:{:g} mm is outside the eccentric calibration of rig '{}' "
                                                      "on {} ({:g} to {:g} mm)",
                                                      a_lo_m * 1e3, a_hi_m * 1e3, rig.name, ax, lo * 1e3, hi * 1e3));
    }
  }
}

void run_optimize(const OptimizeArgs& a) {
  const auto [a_lo_mm, a_hi_mm] = parse_range(a.amplitudes_mm, "--amplitudes-mm");
  const auto [f_lo, f_hi] = parse_range(a.frequencies_hz, "--frequencies-hz");
  require_positive(a_lo_mm, "--amplitudes-mm");
  require_positive(f_lo, "--frequencies-hz");
  require_positive(a.duration_s, "--duration-s");
  const std::string axes = parse_axes(a.axes);
  twin::BayesOptOptions bo;
  bo.budget = a.budget;
  bo.batch = a.jobs;
  // 40 % of the budget, 6 to 20 runs (bayes_opt.hpp, measured on docs/optimize_grid.json).
  bo.initial = a.initial > 0 ? a.initial : twin::recommended_initial_design(a.budget, 2);
  bo.seed = a.design_seed;
  bo.explore_every = a.explore_every;
  if (a.replicas < 1) throw InputError("--replicas", "at least 1");
  if (a.budget < bo.initial) {
    throw InputError("--budget", fmt::format("the initial design alone needs {} runs; got {} (or set --initial)",
                                             bo.initial, a.budget));
  }
  twin::TwinOptions o = make_twin_options(a.size);
  const twin::TwinContext ctx = make_twin_context(a.db, 1);
  db::Powder powder;
  db::Container container;
  std::string calibration_used, series;
  std::vector<Evaluated> runs;
  twin::BayesOptResult result;
  std::vector<twin::SettledBedHandle> beds;
  FlagNames flags = twin_flag_names();
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    std::tie(powder, container) = find_powder_and_container(conn, a.powder, a.container);
    if (const auto rig = rig_for(conn, a, powder, container)) check_rig_box(*rig, axes, a_lo_mm * 1e-3, a_hi_mm * 1e-3, f_hi);
    calibration_used = apply_calibration(conn, powder, a.calibration, o);
    if (!calibration_used.empty()) spdlog::info("contact parameters from {}", calibration_used);
    const twin::TwinBed plan = twin::plan_shared_bed(conn, ctx, powder, container, o);
    std::vector<twin::TwinOptions> per_replica;
    for (int k = 0; k < a.replicas; ++k) {
      per_replica.push_back(o);
      per_replica.back().replica = k;
    }
    beds = twin::ensure_settled_beds(conn, ctx, powder, container, plan, per_replica, a.jobs);
    series = fmt::format("optimize {} in {}", powder.name, container.name);
    ProgressLine line(fmt::format("optimize '{}'", series));
    auto evaluate = [&](const Eigen::MatrixXd& unit) {
      std::vector<twin::TwinRunRequest> requests;
      std::vector<Evaluated> batch;
      for (Eigen::Index r = 0; r < unit.rows(); ++r) {
        Evaluated e;
        e.amplitude_m = (a_lo_mm + unit(r, 0) * (a_hi_mm - a_lo_mm)) * 1e-3;
        e.frequency_hz = f_lo + unit(r, 1) * (f_hi - f_lo);
        twin::TwinRunRequest q;
        q.kind = db::SimulationKind::sweep;
        q.powder_id = powder.id;
        q.container_id = container.id;
        q.series_name = series;
        // The stored scene holds 12 digits; so does the request, so a resumed design matches.
        for (const char ax : axes) q.axes.push_back({ax, twin::stored_value(e.amplitude_m), twin::stored_value(e.frequency_hz), 0.0});
        requests.push_back(std::move(q));
        batch.push_back(e);
      }
      twin::BatchOptions bopt;
      bopt.jobs = a.jobs;
      const std::size_t done_before = runs.size();
      bopt.on_progress = [&](const twin::BatchProgress& pr) {
        line.update((static_cast<double>(done_before) + pr.fraction * static_cast<double>(pr.total)) / a.budget,
                    pr.elapsed_s, fmt::format("{}/{} runs", done_before + pr.stored + pr.finished, a.budget));
      };
      const std::vector<twin::PointPrediction> preds =
          twin::predict_points(conn, ctx, beds, o, requests, a.duration_s, bopt);
      std::vector<twin::Evaluation> out;
      for (std::size_t i = 0; i < preds.size(); ++i) {
        batch[i].p = preds[i];
        spdlog::info("optimize: A {:.4f} mm, f {:.3f} Hz: {:.4f} ± {:.4f}{} (simulation {})", batch[i].amplitude_m * 1e3,
                     batch[i].frequency_hz, preds[i].value, preds[i].u, preds[i].fallback ? " (last reading)" : "",
                     preds[i].simulation_id);
        out.push_back({preds[i].value, preds[i].u_random});
        runs.push_back(batch[i]);
      }
      return out;
    };
    result = twin::maximize(evaluate, 2, bo);
  }, flags);

  const double opt_a_mm = a_lo_mm + result.optimum.x[0] * (a_hi_mm - a_lo_mm);
  const double opt_f = f_lo + result.optimum.x[1] * (f_hi - f_lo);
  const double gamma = model::vibration_intensity(opt_a_mm * 1e-3, opt_f);
  // The optimum's u: the surrogate's latent sd with the part of the runs' u that all of them share
  // (size error, container correction: point_prediction.hpp), rms over the runs.
  double shared2 = 0.0;
  for (const Evaluated& e : runs) shared2 += std::max(0.0, e.p.u * e.p.u - e.p.u_random * e.p.u_random);
  const double u_shared = runs.empty() ? 0.0 : std::sqrt(shared2 / static_cast<double>(runs.size()));
  const double u_optimum = std::hypot(result.optimum.sd, u_shared);
  if (a.json) {
    nlohmann::json arr = nlohmann::json::array();
    for (const Evaluated& e : runs) {
      arr.push_back({{"amplitude_mm", e.amplitude_m * 1e3}, {"frequency_hz", e.frequency_hz},
                     {"packing_density", e.p.value}, {"packing_density_u", e.p.u},
                     {"packing_density_u_random", e.p.u_random},
                     {"simulation_id", e.p.simulation_id},
                     {"prediction_id", e.p.prediction_id > 0 ? nlohmann::json(e.p.prediction_id) : nlohmann::json()},
                     {"reused", e.p.reused}, {"fallback", e.p.fallback}});
    }
    nlohmann::json j{{"powder", powder.name}, {"container", container.name}, {"axes", axes},
                     {"duration_s", a.duration_s}, {"series_name", series}, {"budget", a.budget},
                     {"initial_design", bo.initial}, {"batch", a.jobs}, {"rounds", result.rounds},
                     {"replicas", a.replicas},
                     {"calibration_id", o.calibration_id > 0 ? nlohmann::json(o.calibration_id) : nlohmann::json()},
                     {"optimum", {{"amplitude_mm", opt_a_mm}, {"frequency_hz", opt_f}, {"vibration_intensity", gamma},
                                  {"packing_density", result.optimum.mean},
                                  {"packing_density_u", u_optimum},
                                  {"packing_density_u_surrogate", result.optimum.sd},
                                  {"packing_density_u_shared", u_shared}}},
                     {"probability_better_elsewhere", result.probability_better_elsewhere},
                     {"runs", arr}};
    print_json(j);
    return;
  }
  std::cout << fmt::format("optimize '{}': {} runs ({} reused) in {} rounds, axes {}, {:g} s of vibration\n", series,
                           runs.size(), std::count_if(runs.begin(), runs.end(), [](const Evaluated& e) { return e.p.reused; }),
                           result.rounds, axes, a.duration_s);
  std::cout << "contact parameters: "
            << (calibration_used.empty() ? std::string("the material's own (no calibration)") : calibration_used) << "\n";
  std::cout << fmt::format("{:>8} {:>8} {:>7} {:>9} {:>7} {:>7}\n", "A_mm", "f_hz", "gamma", "density", "u", "sim_id");
  for (const Evaluated& e : runs) {
    std::cout << fmt::format("{:>8.4f} {:>8.3f} {:>7.3f} {:>9.4f} {:>7.4f} {:>7}{}\n", e.amplitude_m * 1e3,
                             e.frequency_hz, model::vibration_intensity(e.amplitude_m, e.frequency_hz), e.p.value,
                             e.p.u, e.p.simulation_id, e.p.fallback ? "  (last reading)" : "");
  }
  std::cout << fmt::format("optimum: A {:.4f} mm, f {:.3f} Hz (Gamma {:.3f}): predicted density {:.4f} ± {:.4f}; "
                           "probability that another point of the box is better: {:.2f}\n",
                           opt_a_mm, opt_f, gamma, result.optimum.mean, u_optimum,
                           result.probability_better_elsewhere);
}

}  // namespace

void add_optimize_command(CLI::App& root) {
  auto a = std::make_shared<OptimizeArgs>();
  auto* cmd = root.add_subcommand("optimize", "the vibration (A, f) the twin predicts packs densest: Bayesian "
                                              "optimisation of its predicted density over a box, resumable");
  add_db_option(cmd, a->db, "project SQLite file");
  cmd->add_option("--powder", a->powder, "powder name or id")->required();
  cmd->add_option("--container", a->container, "container name or id")->required();
  cmd->add_option("--amplitudes-mm", a->amplitudes_mm, "amplitude box LO:HI (mm), e.g. 0.1:0.5")->required();
  cmd->add_option("--frequencies-hz", a->frequencies_hz, "frequency box LO:HI (Hz), e.g. 5:35")->required();
  cmd->add_option("--axes", a->axes, "axes that vibrate with A and f (the paper's 2-D: xz)")->capture_default_str();
  cmd->add_option("--duration-s", a->duration_s, "vibration duration each prediction extrapolates to (s)")
      ->capture_default_str();
  cmd->add_option("--budget", a->budget, "points (predictions) in all, the initial design included; each point "
                                         "runs --replicas beds")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--initial", a->initial, "runs of the initial Latin hypercube (default: 40 % of the budget, at "
                                           "least 2 d + 2 = 6 and at most 20)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--jobs", a->jobs, "runs at once (threads, each DEM run single-threaded); each round of the "
                                     "design proposes this many")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--replicas", a->replicas,
                  "beds per point (insertion seeds); their scatter is each prediction's run-to-run u, which the "
                  "surrogate needs to tell a better point from a lucky bed (the budget counts points)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--explore-every", a->explore_every,
                  "every K-th round after the initial design takes the point of largest uncertainty instead of "
                  "the largest expected improvement (0: never); finds a narrow peak the initial design missed more "
                  "often, at the cost of runs (docs/calibration.md)")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  cmd->add_option("--design-seed", a->design_seed, "seed of the design (hypercube, acquisition's candidates)")
      ->capture_default_str();
  cmd->add_option("--rig", a->rig, "rig whose motors and eccentric calibration bound the box (default: that of the "
                                   "newest experiment of the powder in the container)");
  add_twin_size_options(cmd, a->size);
  add_calibration_option(cmd, a->calibration);
  cmd->add_flag("--json", a->json, "print JSON (keys carry units)");
  cmd->callback([a] { run_optimize(*a); });
}

}  // namespace rigtwin::app
