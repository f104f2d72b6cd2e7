// `rigtwin calibrate`: the twin's contact parameters fitted to the lab's own experiments
// (issue 15; twin/calibration.hpp, docs/calibration.md). Each design point is a set of contact
// parameters run as the twin of every chosen experiment (twin_experiment: its measured
// vibration, its bed, its duration), so the runs and predictions are the ones `twin run` stores;
// the design is deterministic, so a killed calibration run again reuses every stored run. The
// posterior is stored as the powder's active calibration, which `twin run`, `sweep` and
// `optimize` then use. `calibrate list | show ID | activate ID` read and choose them.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/calibration.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "rigtwin/twin/vibration.hpp"
#include "twin_cli.hpp"

namespace rigtwin::app {
namespace {

struct CalibrateArgs {
  std::string db = cDefaultDbFile, experiments, powder, container, params;
  std::vector<std::string> priors;
  int budget = 0, jobs = 1, replicas = 1;
  std::uint64_t design_seed = 1;
  bool json = false;
  std::int64_t id = 0;
  TwinCliArgs size;
};

/// --params and --prior NAME=LO:HI as the calibrated parameters (default priors otherwise).
std::vector<twin::CalibratedParameter> parameters_of(const CalibrateArgs& a) {
  std::vector<twin::CalibratedParameter> ps;
  std::set<std::string> seen;
  for (const std::string& n : split_names(a.params)) {
    if (!seen.insert(n).second) throw InputError("--params", fmt::format("'{}' given twice", n));
    ps.push_back(twin::default_prior(n, "--params"));
  }
  if (ps.empty()) throw InputError("--params", "name the parameters to calibrate, e.g. friction,rolling_friction");
  for (const std::string& pr : a.priors) {
    const std::size_t eq = pr.find('=');
    if (eq == std::string::npos) throw InputError("--prior", fmt::format("expected NAME=LO:HI, got '{}'", pr));
    const std::string name = pr.substr(0, eq);
    auto it = std::find_if(ps.begin(), ps.end(), [&](const auto& p) { return p.name == name; });
    if (it == ps.end()) {
      throw InputError("--prior", fmt::format("'{}' is not among --params ({})", name, a.params));
    }
    const auto [lo, hi] = parse_range(pr.substr(eq + 1), "--prior");
    it->lo = lo;
    it->hi = hi;
    twin::check_prior(*it, "--prior");
  }
  return ps;
}

/// The experiments to fit, checked before anything runs: each with an Eq. 8 density after
/// vibration and a sensor run of its carrying table; all of one powder.
std::vector<db::Experiment> chosen_experiments(db::Connection& conn, const CalibrateArgs& a) {
  std::vector<db::Experiment> out;
  if (!a.experiments.empty()) {
    if (!a.powder.empty() || !a.container.empty()) {
      throw InputError("--experiments", "give --experiments or --powder with --container, not both");
    }
    for (const double v : parse_number_list(a.experiments, "--experiments")) {
      const auto id = static_cast<std::int64_t>(v);
      if (static_cast<double>(id) != v || id <= 0) throw InputError("--experiments", fmt::format("expected ids, got {:g}", v));
      try {
        out.push_back(db::get_experiment(conn, id));
      } catch (const InputError&) {
        throw InputError("--experiments", fmt::format("experiment {} not found (see `rigtwin experiment list`)", id));
      }
    }
  } else {
    if (a.powder.empty() || a.container.empty()) {
      throw InputError("--experiments", "give the experiments (--experiments 3,5,8) or --powder and --container");
    }
    const auto [p, c] = find_powder_and_container(conn, a.powder, a.container);
    for (const db::Experiment& e : db::list_experiments(conn)) {
      if (e.powder_id == p.id && e.container_id == c.id && e.phases.size() >= 2) out.push_back(db::get_experiment(conn, e.id));
    }
    if (out.empty()) {
      throw InputError("--powder", fmt::format("no experiment of '{}' in '{}' has heights after vibration", a.powder,
                                               a.container));
    }
  }
  for (const db::Experiment& e : out) {
    if (e.powder_id != out.front().powder_id) {
      throw InputError("--experiments", fmt::format("a calibration is of one powder: experiment {} is of '{}', "
                                                    "experiment {} of '{}'",
                                                    out.front().id, out.front().powder_name, e.id, e.powder_name));
    }
    const bool has_after = std::any_of(e.phases.begin(), e.phases.end(), [](const auto& ph) { return ph.phase == "after"; });
    if (!has_after) {
      throw InputError("--experiments", fmt::format("experiment {} has no heights after vibration: nothing to fit "
                                                    "(add them with `rigtwin experiment add --heights-after-mm`)",
                                                    e.id));
    }
  }
  return out;
}

const db::PhaseDensity& after_phase(const db::Experiment& e) {
  return *std::find_if(e.phases.begin(), e.phases.end(), [](const auto& ph) { return ph.phase == "after"; });
}

nlohmann::json calibration_json(const db::CalibrationRecord& r) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : r.parameters) {
    params[p.name] = {{"unit", p.unit}, {"prior", {p.prior_lo, p.prior_hi}}, {"mean", p.mean}, {"sd", p.sd},
                      {"ci68", {p.ci68_lo, p.ci68_hi}}, {"ci95", {p.ci95_lo, p.ci95_hi}}};
  }
  nlohmann::json ex = nlohmann::json::array();
  for (const auto& e : r.experiments) {
    ex.push_back({{"experiment_id", e.experiment_id}, {"measured", e.measured}, {"measured_u", e.measured_u},
                  {"calibrated", e.calibrated}, {"calibrated_u", e.calibrated_u}, {"residual_z", e.residual_z}});
  }
  nlohmann::json j{{"calibration_id", r.id}, {"powder_id", r.powder_id}, {"created_at", r.created_at},
                   {"code_version", r.code_version}, {"active", r.active}, {"parameters", params},
                   {"experiments", ex}, {"prediction_ids", r.prediction_ids}};
  const nlohmann::json summary = nlohmann::json::parse(r.summary_json, nullptr, false);
  if (!summary.is_discarded()) {
    for (const auto& [k, v] : summary.items()) j[k] = v;
  }
  return j;
}

void print_calibration_text(const db::CalibrationRecord& r) {
  std::cout << fmt::format("calibration {} of powder {}{} ({}, {})\n", r.id, r.powder_id, r.active ? " (active)" : "",
                           r.created_at, r.code_version);
  std::cout << fmt::format("{:>18} {:>12} {:>12} {:>10} {:>25} {:>25}\n", "parameter", "prior_lo", "prior_hi", "mean",
                           "68 %", "95 %");
  for (const auto& p : r.parameters) {
    std::cout << fmt::format("{:>18} {:>12.4g} {:>12.4g} {:>10.4g} {:>25} {:>25}{}\n", p.name, p.prior_lo, p.prior_hi,
                             p.mean, fmt::format("[{:.4g}, {:.4g}]", p.ci68_lo, p.ci68_hi),
                             fmt::format("[{:.4g}, {:.4g}]", p.ci95_lo, p.ci95_hi), p.unit == "1" ? "" : " " + p.unit);
  }
  std::cout << fmt::format("{:>10} {:>9} {:>7} {:>10} {:>7} {:>7}\n", "experiment", "measured", "u", "calibrated", "u",
                           "z");
  for (const auto& e : r.experiments) {
    std::cout << fmt::format("{:>10} {:>9.4f} {:>7.4f} {:>10.4f} {:>7.4f} {:>+7.2f}\n", e.experiment_id, e.measured,
                             e.measured_u, e.calibrated, e.calibrated_u, e.residual_z);
  }
}

void run_calibrate(const CalibrateArgs& a) {
  const std::vector<twin::CalibratedParameter> params = parameters_of(a);
  if (a.budget <= 0) throw InputError("--budget", "give the number of twin runs the calibration may make");
  if (a.replicas < 1) throw InputError("--replicas", "at least 1");
  twin::TwinOptions base = make_twin_options(a.size);
  base.replicas = a.replicas;
  const twin::TwinContext ctx = make_twin_context(a.db, 1);
  twin::CalibrationResult res;
  db::CalibrationRecord rec;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const std::vector<db::Experiment> exps = chosen_experiments(conn, a);
    std::vector<twin::CalibrationTarget> targets;
    for (const db::Experiment& e : exps) {
      const twin::MeasuredVibration mv = twin::measured_vibration(conn, e);
      const std::vector<twin::TwinAxis> axes = mv.twin_axes();
      if (axes.empty()) {
        throw InputError("--experiments", fmt::format("experiment {}: its sensor run {} shows no axis moving", e.id, mv.run_id));
      }
      const auto big = std::max_element(axes.begin(), axes.end(),
                                        [](const auto& x, const auto& y) { return x.amplitude_m < y.amplitude_m; });
      const model::DensityResult& d = after_phase(e).density;
      targets.push_back({e.id, d.packing_density, d.standard_uncertainty, {big->amplitude_m * 1e3, big->frequency_hz}});
    }
    twin::CalibrationOptions co;
    co.budget_runs = a.budget;
    co.batch = std::max(1, a.jobs);
    co.seed = a.design_seed;
    std::vector<std::int64_t> prediction_ids;
    // A round's design points for every experiment in one batch (twin_experiments): the beds
    // settled and the runs run `--jobs` at a time.
    auto evaluate = [&](const std::vector<std::vector<double>>& thetas) {
      std::vector<twin::ExperimentTwinJob> jobs;
      for (const std::vector<double>& th : thetas) {
        twin::TwinOptions o = base;
        o.contact = twin::contact_of(params, th);
        for (const twin::CalibrationTarget& t : targets) jobs.push_back({t.experiment_id, o});
      }
      twin::PredictionRequest req;
      req.jobs = std::max(1, a.jobs);
      req.fallback_to_last_reading = true;
      ProgressLine line(fmt::format("calibrate: {} parameter point(s) x {} experiment(s)", thetas.size(), targets.size()));
      req.on_progress = [&](double f, double e) { line.update(f, e); };
      const std::vector<twin::ExperimentTwin> twins = twin::twin_experiments(conn, ctx, jobs, req);
      std::vector<std::vector<twin::TargetPrediction>> out;
      std::size_t k = 0;
      for (const std::vector<double>& th : thetas) {
        std::vector<twin::TargetPrediction> row;
        std::string values;
        for (std::size_t j = 0; j < targets.size(); ++j, ++k) {
          if (const auto& fb = twins[k].fallback) {
            row.push_back({fb->value, fb->u, 0, fb->u});
            values += fmt::format(" {:.4f} (last reading)", fb->value);
            continue;
          }
          const db::PredictionRecord& p = twins[k].prediction.record;
          row.push_back({p.value, p.u, p.id, std::min(p.u, std::hypot(p.u_replicas, p.u_extrapolation))});
          prediction_ids.push_back(p.id);
          values += fmt::format(" {:.4f}", p.value);
        }
        std::string theta_text;
        for (std::size_t i = 0; i < th.size(); ++i) theta_text += fmt::format("{}{} {:.4g}", i ? ", " : "", params[i].name, th[i]);
        spdlog::info("calibrate: {} ->{}", theta_text, values);
        out.push_back(std::move(row));
      }
      return out;
    };
    res = twin::calibrate(params, targets, evaluate, co);

    rec.powder_id = exps.front().powder_id;
    rec.code_version = ctx.code_version;
    rec.status = "budget";
    rec.active = true;
    for (const twin::ParameterPosterior& p : res.parameters) {
      rec.parameters.push_back({p.parameter.name, p.parameter.unit, p.parameter.lo, p.parameter.hi, p.mean, p.sd,
                                p.ci68[0], p.ci68[1], p.ci95[0], p.ci95[1]});
    }
    for (const twin::TargetFit& f : res.targets) {
      rec.experiments.push_back({f.target.experiment_id, f.target.measured, f.target.measured_u, f.calibrated,
                                 f.calibrated_u, f.residual_z});
    }
    std::sort(prediction_ids.begin(), prediction_ids.end());
    prediction_ids.erase(std::unique(prediction_ids.begin(), prediction_ids.end()), prediction_ids.end());
    rec.prediction_ids = prediction_ids;
    nlohmann::json design = nlohmann::json::array();
    for (std::size_t i = 0; i < res.thetas.size(); ++i) {
      nlohmann::json row{{"theta", res.thetas[i]}};
      nlohmann::json preds = nlohmann::json::array();
      for (const auto& p : res.predictions[i]) {
        preds.push_back({{"value", p.value}, {"u", p.u}, {"u_random", p.u_random}, {"fallback", p.prediction_id == 0},
                         {"prediction_id", p.prediction_id > 0 ? nlohmann::json(p.prediction_id) : nlohmann::json()}});
      }
      row["predictions"] = preds;
      design.push_back(row);
    }
    nlohmann::json targets_json = nlohmann::json::array();
    for (const twin::CalibrationTarget& t : targets) {
      targets_json.push_back({{"experiment_id", t.experiment_id}, {"condition", t.condition}});
    }
    nlohmann::json names = nlohmann::json::array();
    for (const auto& p : params) names.push_back(p.name);
    const nlohmann::json summary{
        {"parameter_order", names},
        {"correlation", res.correlation},
        {"runs", static_cast<int>(res.thetas.size() * targets.size())},
        {"rounds", res.rounds},
        {"replicas", a.replicas},
        {"mcmc", {{"acceptance", res.mcmc_acceptance}, {"rhat_max", res.mcmc_rhat}}},
        {"surrogate_check", {{"runs", res.surrogate.runs}, {"rmse", res.surrogate.rmse},
                             {"fraction_within_2sd", res.surrogate.fraction_within_2sd},
                             {"max_abs_z", res.surrogate.max_abs_z}, {"method", "leave-one-out"}}},
        {"design", design},
        // What the live twin needs to rebuild this surrogate (twin/calibrated_surrogate.hpp).
        {"design_seed", a.design_seed},
        {"condition_names", {"amplitude_mm", "frequency_hz"}},
        {"targets", targets_json}};
    rec.summary_json = summary.dump();
    rec.id = db::insert_calibration(conn, rec);
    rec = db::get_calibration(conn, rec.id);
  }, twin_flag_names());
  if (a.json) {
    print_json(calibration_json(rec));
    return;
  }
  print_calibration_text(rec);
  std::cout << fmt::format("{} runs in {} rounds; surrogate leave-one-out: rmse {:.4f}, {:.0f} % within 2 sd; MCMC "
                           "acceptance {:.2f}, R-hat {:.3f}\n",
                           res.thetas.size() * rec.experiments.size(), res.rounds, res.surrogate.rmse,
                           100.0 * res.surrogate.fraction_within_2sd, res.mcmc_acceptance, res.mcmc_rhat);
  if (res.parameters.size() > 1) {
    std::cout << "correlations:";
    for (std::size_t i = 0; i < res.parameters.size(); ++i) {
      for (std::size_t k = i + 1; k < res.parameters.size(); ++k) {
        std::cout << fmt::format(" {}/{} {:+.2f}", res.parameters[i].parameter.name, res.parameters[k].parameter.name,
                                 res.correlation[i][k]);
      }
    }
    std::cout << "\n";
  }
}

}  // namespace

void add_calibrate_command(CLI::App& root) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* cmd = root.add_subcommand("calibrate", "the twin's contact parameters fitted to the lab's experiments "
                                               "(Bayesian, on a surrogate; stored as the powder's active "
                                               "calibration); list | show | activate");
  add_db_option(cmd, a->db, "project SQLite file");
  cmd->add_option("--experiments", a->experiments, "experiment ids to fit, e.g. 3,5,8 (each needs heights after "
                                                   "vibration and a sensor run)");
  cmd->add_option("--powder", a->powder, "with --container: every experiment of this powder with heights after");
  cmd->add_option("--container", a->container, "with --powder");
  cmd->add_option("--params", a->params, "parameters to fit: friction, rolling_friction, surface_energy (J/m2), "
                                         "restitution");
  cmd->add_option("--prior", a->priors, "uniform prior NAME=LO:HI replacing the default range (docs/calibration.md)");
  cmd->add_option("--budget", a->budget, "twin runs in all: parameter points x experiments");
  cmd->add_option("--jobs", a->jobs, "design points proposed per round; replicas run at once")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--replicas", a->replicas, "beds per twin prediction (the surrogate's nugget takes the beds' "
                                             "scatter, so 1 is the default)")
      ->capture_default_str();
  cmd->add_option("--design-seed", a->design_seed, "seed of the design and the MCMC")->capture_default_str();
  add_twin_size_options(cmd, a->size);
  cmd->add_flag("--json", a->json, "print JSON (parameters.NAME.mean, .ci95, runs, experiments)");
  cmd->callback([a, cmd] {
    if (!cmd->get_subcommands().empty()) return;
    run_calibrate(*a);
  });

  auto* list = cmd->add_subcommand("list", "stored calibrations");
  add_db_option(list, a->db, "project SQLite file");
  list->add_option("--powder", a->powder, "only this powder's");
  list->add_flag("--json", a->json, "print JSON");
  list->callback([a] {
    std::vector<db::CalibrationRecord> all;
    with_db_errors([&] {
      auto conn = open_db_for_read(a->db);
      std::optional<std::int64_t> pid;
      if (!a->powder.empty()) {
        const auto p = db::find_powder(conn, a->powder);
        if (!p) throw InputError("--powder", fmt::format("powder '{}' not found", a->powder));
        pid = p->id;
      }
      all = db::list_calibrations(conn, pid);
    });
    if (a->json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& r : all) j.push_back(calibration_json(r));
      print_json(j);
      return;
    }
    if (all.empty()) std::cout << "no calibrations stored\n";
    for (const auto& r : all) {
      std::vector<std::string> parts;
      for (const auto& p : r.parameters) parts.push_back(fmt::format("{} {:.4g} [{:.4g}, {:.4g}]", p.name, p.mean, p.ci95_lo, p.ci95_hi));
      std::cout << fmt::format("{:>4} powder {}{}: {}; {} experiments\n", r.id, r.powder_id, r.active ? " (active)" : "",
                               fmt::join(parts, ", "), r.experiments.size());
    }
  });
  auto* show = cmd->add_subcommand("show", "one calibration: posterior, experiments, surrogate check");
  add_db_option(show, a->db, "project SQLite file");
  show->add_option("id", a->id, "calibration id")->required();
  show->add_flag("--json", a->json, "print JSON");
  show->callback([a] {
    db::CalibrationRecord r;
    with_db_errors([&] {
      auto conn = open_db_for_read(a->db);
      r = db::get_calibration(conn, a->id);
    });
    if (a->json) print_json(calibration_json(r));
    else print_calibration_text(r);
  });
  auto* act = cmd->add_subcommand("activate", "make a calibration its powder's active one");
  add_db_option(act, a->db, "project SQLite file");
  act->add_option("id", a->id, "calibration id")->required();
  act->callback([a] {
    with_db_errors([&] {
      auto conn = open_db_for_read(a->db);
      db::activate_calibration(conn, a->id);
    });
    std::cout << fmt::format("calibration {} is active\n", a->id);
  });
}

}  // namespace rigtwin::app
