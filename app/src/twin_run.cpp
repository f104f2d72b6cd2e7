// The twin runner (see twin_run.hpp; docs/twin.md).
#include "twin_run.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "db_cli.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/sim/build.hpp"

#ifndef RIGTWIN_GIT_COMMIT
#define RIGTWIN_GIT_COMMIT "unknown"
#endif

namespace rigtwin::app {
namespace {

namespace fs = std::filesystem;
constexpr double cNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json physics_json(const sim::RunReport& rep, const std::vector<std::string>& notes,
                            const std::vector<std::string>& limitations) {
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& t : rep.physics)
    terms.push_back({{"term", t.name}, {"model", t.model}, {"active", t.active}, {"reason", t.reason}});
  return {{"terms", terms}, {"dt_reason", rep.dt_reason}, {"notes", notes}, {"limitations", limitations},
          {"stages", [&] {
             nlohmann::json s = nlohmann::json::array();
             for (const auto& st : rep.stages)
               s.push_back({{"name", st.name}, {"kind", st.kind}, {"steps", st.steps}, {"end_time_s", st.end_time_s},
                            {"stop_reason", st.stop_reason}});
             return s;
           }()}};
}

void add_measurement_results(const sim::Measurements& m, std::vector<db::SimulationResult>& out) {
  static const char* cNames[] = {"packing_density_a", "packing_density_b", "packing_density_c"};
  for (std::size_t i = 0; i < 3; ++i) {
    const bool ok = i < m.slabs.size() && i < m.slab_below_surface.size() && m.slab_below_surface[i];
    out.push_back({cNames[i], ok ? m.slabs[i].packing_fraction : cNaN, ""});
    if (i < m.slabs.size()) {
      out.push_back({std::string("position_") + "abc"[i] + "_height_m", m.slabs[i].spec.centre_above_floor_m, "m"});
    }
  }
  out.push_back({"packing_density_bulk_eq8", m.bulk ? m.bulk->packing_density : cNaN, ""});
  out.push_back({"packing_density_bulk_eq8_u", m.bulk ? m.bulk->standard_uncertainty : cNaN, ""});
  out.push_back({"bed_height_m", m.bulk ? m.bulk->mean_height_m : cNaN, "m"});
  out.push_back({"packing_fraction_peer", m.peer ? m.peer->packing_fraction : cNaN, ""});
  out.push_back({"coordination_number", m.coordination_number, ""});
}

void add_run_results(const sim::RunReport& rep, std::vector<db::SimulationResult>& out) {
  out.push_back({"simulated_time_s", rep.simulated_time_s, "s"});
  out.push_back({"steps", static_cast<double>(rep.steps), ""});
  out.push_back({"kinetic_energy_j", rep.kinetic_energy_j, "J"});
  out.push_back({"max_overlap_over_radius", rep.max_overlap_over_radius, ""});
  out.push_back({"particles_lost", static_cast<double>(rep.particles_lost), ""});
}

void add_bed_results(const TwinBed& b, std::vector<db::SimulationResult>& out) {
  out.push_back({"scale", b.scale, ""});
  out.push_back({"twin_diameter_m", b.diameter_m, "m"});
  out.push_back({"twin_fill_height_m", b.fill_height_m, "m"});
  out.push_back({"youngs_modulus_pa", b.youngs_modulus_pa, "Pa"});
  out.push_back({"surface_energy_j_m2", b.surface_energy_j_m2, "J/m2"});
}

std::string rel(const fs::path& p, const fs::path& base) { return fs::relative(p, base).generic_string(); }

// What every stored run carries: identity, scene, code, numerics, physics, size and outputs.
db::SimulationRecord run_record(db::SimulationKind kind, const std::string& hash, const std::string& text,
                                const TwinContext& ctx, const TwinOptions& o, const sim::RunReport& rep,
                                const TwinBed& bed, const fs::path& out_dir) {
  db::SimulationRecord r;
  r.kind = kind;
  r.content_hash = hash;
  r.scene_text = text;
  r.code_version = ctx.code_version;
  r.seed = static_cast<std::int64_t>(o.seed);
  r.threads = rep.threads;
  r.dt_s = rep.dt_s;
  r.wall_s = rep.wall_time_s;
  r.physics_json = physics_json(rep, bed.notes, twin_limitations(bed)).dump();
  r.particle_count = static_cast<std::int64_t>(rep.particles);
  r.output_dir = rel(out_dir, ctx.base_dir);
  add_measurement_results(rep.measurements, r.results);
  add_run_results(rep, r.results);
  add_bed_results(bed, r.results);
  return r;
}

}  // namespace

std::string rigtwin_code_version() { return std::string(RIGTWIN_VERSION) + "+g" + RIGTWIN_GIT_COMMIT; }

TwinContext make_twin_context(const std::string& db_file, int threads) {
  TwinContext c;
  c.db_file = db_file;
  c.base_dir = fs::absolute(db_file).parent_path();
  c.code_version = rigtwin_code_version();
  c.threads = threads;
  return c;
}

SettledBedHandle ensure_settled_bed(const TwinContext& ctx, const db::Powder& powder, const db::Container& container,
                                    const TwinBed& bed, const TwinOptions& o) {
  SettledBedHandle h;
  h.bed = bed;
  const std::string text = settle_scene_toml(bed, o);
  const std::string hash = db::content_hash({"settle", text, ctx.code_version});
  std::optional<db::SettledBed> stored;
  with_db_errors([&] {
    auto conn = open_db_for_write(ctx.db_file);
    stored = db::find_settled_bed(conn, hash);
  });
  if (stored) {
    const fs::path file = ctx.base_dir / stored->checkpoint_path;
    std::error_code ec;
    if (fs::exists(file, ec) && db::file_content_hash(file) == stored->checkpoint_hash) {
      h.checkpoint_path = stored->checkpoint_path;
      h.settle_simulation_id = stored->simulation_id.value_or(0);
      h.reused = true;
      spdlog::info("settled bed {} reused ({} particles, {})", hash, stored->particle_count, file.string());
      return h;
    }
    spdlog::warn("settled bed {}: checkpoint {} is missing or changed; settling again", hash, file.string());
  }
  const fs::path out = ctx.base_dir / "twin" / "beds" / hash;
  spdlog::info("settling {} particles of '{}' in '{}' (scaled to {:.3f} mm) -> {}", bed.particle_count, powder.name,
               container.name, bed.diameter_m * 1e3, out.string());
  const sim::SceneSpec spec = sim::parse_scene(text, "settle.toml", ctx.base_dir);
  const sim::RunReport rep = sim::run_scene(spec, sim::RunOptions{out, ctx.threads, {}});
  const fs::path ckpt = out / "settled.ckpt";
  db::SimulationRecord r = run_record(db::SimulationKind::settle, hash, text, ctx, o, rep, bed, out);
  r.series_name = "bed " + bed.bed_key;  // settle runs: the shared bed's key (plan_shared_bed)
  r.powder_id = powder.id;
  r.container_id = container.id;
  r.results.push_back({"real_fill_height_m", bed.real_fill_height_m, "m"});
  r.results.push_back({"packing_before", bed.packing_before, ""});
  db::SettledBed b;
  b.scene_hash = hash;
  b.powder_id = powder.id;
  b.container_id = container.id;
  b.checkpoint_path = rel(ckpt, ctx.base_dir);
  b.checkpoint_hash = db::file_content_hash(ckpt);
  b.checkpoint_bytes = static_cast<std::int64_t>(fs::file_size(ckpt));
  b.particle_count = static_cast<std::int64_t>(rep.particles);
  with_db_errors([&] {
    auto conn = open_db_for_write(ctx.db_file);
    db::Transaction tx(conn);  // the settle run and its bed record together
    b.simulation_id = db::insert_simulation(conn, r);
    db::put_settled_bed(conn, b);
    tx.commit();
  });
  h.checkpoint_path = b.checkpoint_path;
  h.settle_simulation_id = *b.simulation_id;
  h.wall_s = rep.wall_time_s;
  spdlog::info("settled in {:.1f} s wall: {} particles, bulk (Eq. 8) {:.4f}", rep.wall_time_s, rep.particles,
               rep.measurements.bulk ? rep.measurements.bulk->packing_density : cNaN);
  return h;
}

TwinBed plan_shared_bed(db::Connection& conn, const TwinContext& ctx, const db::Powder& powder,
                        const db::Container& container, const TwinOptions& o,
                        std::optional<std::pair<double, double>> fill) {
  std::string base_text;
  if (o.base) base_text = o.base->file.string();
  const std::string key = db::content_hash(
      {ctx.code_version, std::to_string(powder.id), std::to_string(container.id),
       fmt::format("{} {:.17g} {} {:.17g} {:.17g}", o.target_particles, o.dt_s, o.seed, o.settle_s, o.min_radii_across),
       base_text, fill ? fmt::format("{:.17g} {:.17g}", fill->first, fill->second) : std::string("experiments")});
  std::optional<std::pair<double, double>> state = fill;
  if (!state) {
    db::SimulationFilter f;
    f.kind = db::SimulationKind::settle;
    f.powder_id = powder.id;
    f.container_id = container.id;
    f.series_name = "bed " + key;
    const auto settled = db::list_simulations(conn, f);
    if (!settled.empty()) {
      const auto h = settled.back().result("real_fill_height_m");
      const auto rho = settled.back().result("packing_before");
      if (h && rho) state = std::make_pair(*h, *rho);
    }
  }
  if (!state) {
    double h = 0.0, rho = 0.0;
    int n = 0;
    for (const auto& e : db::list_experiments(conn)) {
      if (e.powder_id != powder.id || e.container_id != container.id || e.phases.empty()) continue;
      h += e.phases.front().density.mean_height_m;
      rho += e.phases.front().density.packing_density;
      ++n;
    }
    if (n == 0) {
      throw InputError("--experiment", fmt::format("no experiment of powder '{}' in container '{}' gives the bed "
                                                   "before vibration (Eq. 8 heights); add one with rigtwin experiment "
                                                   "add, or give the sweep --fill-height-mm and --initial-density",
                                                   powder.name, container.name));
    }
    state = std::make_pair(h / n, rho / n);
  }
  TwinBed bed = plan_twin_bed(powder, container, state->first, state->second, o);
  bed.bed_key = key;
  return bed;
}

std::string twin_run_hash(const TwinContext& ctx, const SettledBedHandle& bed, const TwinOptions& o,
                          const TwinRunRequest& q) {
  const std::string text = vibrate_scene_toml(bed.bed, o, bed.checkpoint_path, q.axes);
  return db::content_hash({db::to_string(q.kind), text, ctx.code_version,
                           q.experiment_id ? std::to_string(*q.experiment_id) : std::string("-"), q.series_name});
}

TwinRunOutcome run_twin(const TwinContext& ctx, const SettledBedHandle& bed, const TwinOptions& o,
                        const TwinRunRequest& q, const TwinProgress& progress) {
  TwinRunOutcome out;
  const std::string text = vibrate_scene_toml(bed.bed, o, bed.checkpoint_path, q.axes);
  const std::string hash = twin_run_hash(ctx, bed, o, q);
  std::optional<std::int64_t> existing;
  with_db_errors([&] {
    auto conn = open_db_for_write(ctx.db_file);
    existing = db::find_simulation_by_hash(conn, hash);
    if (existing) out.record = db::get_simulation(conn, *existing, false);
  });
  if (existing) {
    out.simulation_id = *existing;
    out.reused = true;
    return out;
  }
  const sim::SceneSpec spec = sim::parse_scene(text, "twin.toml", ctx.base_dir);
  const fs::path dir = ctx.base_dir / "twin" / "runs" / hash;
  double total_s = 0.0;
  for (const auto& st : spec.stages) total_s += st.max_time_s;

  // Time series at every stage check of the vibrate and rest stages, t from the vibration start.
  std::vector<db::SimulationSeries> series = {{"packing_density_a", {}, {}},       {"packing_density_b", {}, {}},
                                              {"packing_density_c", {}, {}},       {"packing_density_bulk_eq8", {}, {}},
                                              {"packing_fraction_peer", {}, {}},   {"kinetic_energy_j", {}, {}}};
  double t_origin = cNaN;
  const auto wall0 = std::chrono::steady_clock::now();
  sim::RunOptions ro{dir, ctx.threads, {}};
  ro.on_check = [&](const sim::Simulation& s, const sim::StageCheck& c) {
    if (std::isnan(t_origin)) t_origin = c.stage_start_s;
    const double t = s.time_s() - t_origin;
    const sim::Measurements m = sim::measure_bed(s, spec, c.mean_diameter_m);
    for (std::size_t i = 0; i < 3; ++i) {
      const bool ok = i < m.slabs.size() && m.slab_below_surface[i];
      series[i].t_s.push_back(t);
      series[i].values.push_back(ok ? m.slabs[i].packing_fraction : cNaN);
    }
    series[3].t_s.push_back(t);
    series[3].values.push_back(m.bulk ? m.bulk->packing_density : cNaN);
    series[4].t_s.push_back(t);
    series[4].values.push_back(m.peer ? m.peer->packing_fraction : cNaN);
    series[5].t_s.push_back(t);
    series[5].values.push_back(s.kinetic_energy().total_j());
    if (progress) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      progress(total_s > 0.0 ? std::min(1.0, t / total_s) : 1.0, elapsed);
    }
  };
  const sim::RunReport rep = sim::run_scene(spec, ro);

  out.record = run_record(q.kind, hash, text, ctx, o, rep, bed.bed, dir);
  db::SimulationRecord& r = out.record;
  r.experiment_id = q.experiment_id;
  r.powder_id = q.powder_id;
  r.container_id = q.container_id;
  r.series_name = q.series_name;
  double gamma = 0.0;
  r.motion = q.axes;
  for (const TwinAxis& a : q.axes) {
    gamma = std::max(gamma, model::vibration_intensity(a.amplitude_m, a.frequency_hz));  // Eq. 17
  }
  r.results.push_back({"vibration_intensity", gamma, ""});
  // Convergence: change of the Eq. 8 bulk density over the last two periods of the vibration.
  double f_min = q.axes.front().frequency_hz;
  for (const TwinAxis& a : q.axes) f_min = std::min(f_min, a.frequency_hz);
  const auto& bulk = series[3];
  const double t_vib_end = spec.stages.front().max_time_s;
  double change = cNaN;
  double at_end = cNaN;
  for (std::size_t i = 0; i < bulk.t_s.size(); ++i) {
    if (bulk.t_s[i] <= t_vib_end + 1e-12) at_end = bulk.values[i];
  }
  for (std::size_t i = 0; i < bulk.t_s.size(); ++i) {
    if (bulk.t_s[i] <= t_vib_end - 2.0 / f_min + 1e-12) change = std::abs(at_end - bulk.values[i]);
  }
  r.results.push_back({"convergence_bulk_change_2_cycles", change, ""});
  r.results.push_back({"converged", std::isfinite(change) ? (change < 0.005 ? 1.0 : 0.0) : cNaN, ""});
  r.series = std::move(series);
  if (rep.max_overlap_over_radius > 0.1) {
    spdlog::warn("twin run: largest overlap {:.3f} r: the softened modulus is at its limit; lower --dt-s",
                 rep.max_overlap_over_radius);
  }
  with_db_errors([&] {
    auto conn = open_db_for_write(ctx.db_file);
    out.simulation_id = db::insert_simulation(conn, r);
  });
  r.id = out.simulation_id;
  return out;
}

}  // namespace rigtwin::app

#include "twin_vibration.hpp"

namespace rigtwin::app {

ExperimentTwin twin_experiment(const TwinContext& ctx, std::int64_t experiment_id, const TwinOptions& o,
                               const TwinProgress& progress) {
  ExperimentTwin t;
  std::vector<TwinAxis> axes;
  TwinBed plan;
  with_db_errors([&] {
    auto conn = open_db_for_read(ctx.db_file);
    t.experiment = db::get_experiment(conn, experiment_id);
    const auto powder = db::find_powder(conn, std::to_string(t.experiment.powder_id));
    const auto container = db::find_container(conn, std::to_string(t.experiment.container_id));
    if (!powder || !container) throw InputError("--experiment", "the experiment's powder or container is gone");
    t.powder = *powder;
    t.container = *container;
    if (t.experiment.phases.empty()) {
      throw InputError("--experiment", fmt::format("experiment {} has no bed heights before vibration; they set the "
                                                   "twin's particle count (Eq. 8)", experiment_id));
    }
    const MeasuredVibration mv = measured_vibration(conn, t.experiment);
    t.sensor_run_id = mv.run_id;
    axes = mv.twin_axes();
    plan = plan_shared_bed(conn, ctx, t.powder, t.container, o);
  });
  for (const TwinAxis& a : axes) {
    spdlog::info("experiment {}: {} axis A = {:.4f} mm, f = {:.3f} Hz, phi = {:+.3f} rad (sensor run {})", experiment_id,
                 a.axis, a.amplitude_m * 1e3, a.frequency_hz, a.phase_rad, t.sensor_run_id);
  }
  t.bed = ensure_settled_bed(ctx, t.powder, t.container, plan, o);
  TwinRunRequest q;
  q.kind = db::SimulationKind::twin;
  q.experiment_id = experiment_id;
  q.powder_id = t.powder.id;
  q.container_id = t.container.id;
  q.axes = axes;
  t.run = run_twin(ctx, t.bed, o, q, progress);
  return t;
}

}  // namespace rigtwin::app
