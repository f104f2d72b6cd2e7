// The twin of one stored experiment (see experiment.hpp).
#include "rigtwin/twin/experiment.hpp"

#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "rigtwin/twin/batch.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/vibration.hpp"

namespace rigtwin::twin {

namespace {

/// An experiment's twin ready to settle and run: checked inputs, plan, request, duration.
struct PreparedTwin {
  ExperimentTwin t;
  TwinOptions options;
  double duration_s = 0.0;
  TwinBed plan;
  TwinRunRequest request;
};

PreparedTwin prepare_twin(db::Connection& conn, const TwinContext& ctx, std::int64_t experiment_id,
                          const TwinOptions& o, const PredictionRequest& req) {
  PreparedTwin pt;
  pt.options = o;
  ExperimentTwin& t = pt.t;
  if (o.replicas < 1) {
    throw TwinError(Subject::replicas, fmt::format("a prediction needs at least 1 replica (3 or more for an error "
                                                   "bar from the beds' scatter), got {}",
                                                   o.replicas));
  }
  try {
    t.experiment = db::get_experiment(conn, experiment_id);
  } catch (const InputError& e) {
    if (e.where() != "experiment") throw;
    throw TwinError(Subject::experiment,
                    fmt::format("experiment {} not found (see `rigtwin experiment list`)", experiment_id));
  }
  pt.duration_s = req.duration_s.value_or(t.experiment.vibration_duration_s);
  if (!(pt.duration_s > 0.0) || !std::isfinite(pt.duration_s)) {
    throw TwinError(Subject::duration,
                    fmt::format("experiment {} has no vibration duration stored (got {:g} s); the prediction "
                                "extrapolates to it: give it with --duration-s",
                                experiment_id, pt.duration_s));
  }
  const auto powder = db::find_powder(conn, std::to_string(t.experiment.powder_id));
  const auto container = db::find_container(conn, std::to_string(t.experiment.container_id));
  if (!powder || !container) {
    throw TwinError(Subject::experiment, fmt::format("experiment {}: its powder or container is gone", experiment_id));
  }
  t.powder = *powder;
  t.container = *container;
  if (t.experiment.phases.empty()) {
    throw TwinError(Subject::experiment, fmt::format("experiment {} has no bed heights before vibration; they set "
                                                     "the twin's particle count (Eq. 8)",
                                                     experiment_id));
  }
  const MeasuredVibration mv = measured_vibration(conn, t.experiment);
  t.sensor_run_id = mv.run_id;
  const std::vector<TwinAxis> axes = mv.twin_axes();
  if (!axes.empty() && o.settle_window_cycles == 0.0) {
    // Without the stop rule (whose own minimum scene_spec.cpp checks) the cap alone sets the
    // readings: refuse a cap too short to fit before any bed is settled or run.
    const StrobePlan sp = strobe_plan(axes);
    const double f_min = 1.0 / sp.period_s;
    const double length_s = vibration_length_s(o, f_min);
    const int readings = length_s >= sp.first_s ? static_cast<int>(std::floor((length_s - sp.first_s) / sp.period_s)) + 1 : 0;
    if (readings < cMinFitReadings) {
      throw TwinError(Subject::stop_rule,
                      fmt::format("a prediction fits at least {} stroboscopic readings (one per cycle), but the "
                                  "vibration capped at {:.4g} s ({:g} cycles at {:.4g} Hz, at most {:.4g} s) gives {}",
                                  cMinFitReadings, length_s, o.cycles, f_min, o.max_vibration_s, readings));
    }
  }
  pt.plan = plan_shared_bed(conn, ctx, t.powder, t.container, o);
  for (const TwinAxis& a : axes) {
    spdlog::info("experiment {}: {} axis A = {:.4f} mm, f = {:.3f} Hz, phi = {:+.3f} rad (sensor run {})", experiment_id,
                 a.axis, a.amplitude_m * 1e3, a.frequency_hz, a.phase_rad, t.sensor_run_id);
  }
  TwinRunRequest& q = pt.request;
  q.kind = db::SimulationKind::twin;
  q.experiment_id = experiment_id;
  q.powder_id = t.powder.id;
  q.container_id = t.container.id;
  q.axes = axes;
  if (o.drive == Drive::series) q.traces = mv.traces();
  // Checked before any bed is settled: the vibration scene (the cap against the stop rule's
  // window; for the series drive, that every moving channel can be replayed).
  (void)vibrate_scene(pt.plan, o, ctx.base_dir, "settled.ckpt", axes, q.traces);
  return pt;
}

}  // namespace

std::vector<ExperimentTwin> twin_experiments(db::Connection& conn, const TwinContext& ctx,
                                             const std::vector<ExperimentTwinJob>& jobs, const PredictionRequest& req) {
  // Every input of every job is checked before anything is settled or run.
  std::vector<PreparedTwin> prepared;
  prepared.reserve(jobs.size());
  for (const ExperimentTwinJob& j : jobs) prepared.push_back(prepare_twin(conn, ctx, j.experiment_id, j.options, req));
  // One bed per replica (its own insertion seed), settled once and reused; all of them at once.
  std::vector<BedRequest> beds;
  for (const PreparedTwin& pt : prepared) {
    for (int k = 0; k < pt.options.replicas; ++k) {
      beds.push_back({&pt.t.powder, &pt.t.container, &pt.plan, pt.options});
      beds.back().options.replica = k;
    }
  }
  const std::vector<SettledBedHandle> handles = ensure_settled_beds(conn, ctx, beds, req.jobs);
  std::size_t h = 0;
  for (PreparedTwin& pt : prepared) {
    for (int k = 0; k < pt.options.replicas; ++k) pt.t.beds.push_back(handles[h++]);
  }
  std::vector<BatchRun> items;
  for (const PreparedTwin& pt : prepared) {
    for (const SettledBedHandle& b : pt.t.beds) items.push_back({&b, pt.request, &pt.options});
  }
  BatchOptions batch;
  batch.jobs = req.jobs;
  if (req.on_progress) batch.on_progress = [&](const BatchProgress& p) { req.on_progress(p.fraction, p.elapsed_s); };
  std::vector<TwinRunOutcome> runs = run_batch(conn, ctx, prepared.front().options, items, batch);
  std::vector<ExperimentTwin> out;
  std::size_t r = 0;
  for (PreparedTwin& pt : prepared) {
    ExperimentTwin& t = pt.t;
    std::vector<db::SimulationRecord> records;
    for (int k = 0; k < pt.options.replicas; ++k, ++r) {
      TwinRunOutcome& run = runs[r];
      if (run.reused) run.record = db::get_simulation(conn, run.simulation_id, true);  // stored runs come back without series
      records.push_back(run.record);
      t.runs.push_back(run);
    }
    t.bed = t.beds.front();
    t.run = t.runs.front();
    try {
      t.prediction = predict(records, pt.duration_s, t.experiment.id, ctx.code_version, pt.options.container_correction);
    } catch (const TwinError& e) {
      if (!req.fallback_to_last_reading || e.subject() != Subject::stop_rule) throw;
      t.fallback = last_reading(records, pt.options.container_correction, e.message());
      if (!t.fallback) throw;
      spdlog::warn("experiment {}: {}", t.experiment.id, t.fallback->note);
      out.push_back(std::move(t));
      continue;
    }
    store_prediction(conn, t.prediction);
    spdlog::info("experiment {}: {}", t.experiment.id, prediction_line(t.prediction.record));
    out.push_back(std::move(t));
  }
  return out;
}

ExperimentTwin twin_experiment(db::Connection& conn, const TwinContext& ctx, std::int64_t experiment_id,
                               const TwinOptions& o, const PredictionRequest& req) {
  std::vector<ExperimentTwin> one = twin_experiments(conn, ctx, {{experiment_id, o}}, req);
  return std::move(one.front());
}

}  // namespace rigtwin::twin
