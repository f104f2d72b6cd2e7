// One twin run in four phases (see run.hpp; docs/twin.md).
#include "rigtwin/twin/run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/model/wall_layer.hpp"
#include "rigtwin/sim/build.hpp"
#include "run_record.hpp"

namespace rigtwin::twin {

namespace fs = std::filesystem;
using detail::cNaN;

PreparedRun prepare_run(const TwinContext& ctx, const SettledBedHandle& bed, const TwinOptions& o,
                        const TwinRunRequest& q) {
  PreparedRun p;
  p.request = q;
  p.scene_text = scene_text(vibrate_scene(bed.bed, o, ctx.base_dir, bed.checkpoint_path, q.axes, q.traces), ctx.base_dir);
  p.content_hash = db::content_hash({db::to_string(q.kind), p.scene_text, ctx.code_version,
                                     q.experiment_id ? std::to_string(*q.experiment_id) : std::string("-"),
                                     q.series_name});
  return p;
}

namespace {

/// The Eq. 8 reading of the bed after the rest mapped onto the real container (model/wall_layer.hpp):
/// the twin's layers along its side wall, floor and free surface keep their thickness in
/// diameters, and the real container is the twin's scaled back by 1/s (diameter and bed height).
/// Stored: the mapped value, the correction, the core's fraction and the layer model's two terms;
/// nothing (and a warning) when the twin's bed is too small or shallow to have a core.
void container_correction(db::SimulationRecord& ioRun, const TwinBed& inBed, const sim::RadialProfile& inProfile,
                          const std::optional<sim::BulkDensityResult>& inBulk) {
  if (inProfile.fraction.empty() || !inBulk) {
    spdlog::warn("twin run: no container correction (the bed after the rest has no core clear of its floor and "
                 "surface layers, or no Eq. 8 reading)");
    return;
  }
  try {
    const model::WallLayerModel m =
        model::wall_layer_model(sim::wall_layer_input(inProfile, cWallLayerDiameters * inBed.d_mean_m, *inBulk));
    const double real_radius_m = 0.5 * inBed.real_diameter_m;
    const double real_height_m = inBulk->mean_height_m / inBed.scale;
    const double mapped = model::mapped_eq8_density(m, real_radius_m, real_height_m);
    ioRun.results.push_back({cContainerCorrectedResult, mapped, ""});
    ioRun.results.push_back({cContainerCorrectionResult, mapped - inBulk->packing_density, ""});
    ioRun.results.push_back({"packing_density_core", m.core_fraction, ""});
    ioRun.results.push_back({"wall_layer_side_term", m.side_term, ""});
    ioRun.results.push_back({"wall_layer_vertical_excess_m", m.vertical_excess_m, "m"});
    ioRun.results.push_back({"wall_layer_corner_excess_m2", m.corner_excess_m2, "m2"});
    ioRun.results.push_back({"wall_layer_m", m.layer_m, "m"});
  } catch (const InputError& e) {
    spdlog::warn("twin run: no container correction: {}", e.what());
  }
}

}  // namespace

std::optional<TwinRunOutcome> find_stored_run(db::Connection& conn, const PreparedRun& run) {
  const std::optional<std::int64_t> id = db::find_simulation_by_hash(conn, run.content_hash);
  if (!id) return std::nullopt;
  return TwinRunOutcome{*id, true, db::get_simulation(conn, *id, false)};
}

db::SimulationRecord simulate_run(const TwinContext& ctx, const SettledBedHandle& bed, const TwinOptions& o,
                                  const PreparedRun& run, const TwinProgress& progress) {
  const TwinRunRequest& q = run.request;
  const sim::SceneSpec spec = sim::parse_scene(run.scene_text, "twin.toml", ctx.base_dir);
  const fs::path dir = ctx.base_dir / "twin" / "runs" / run.content_hash;
  double total_s = 0.0;
  for (const auto& st : spec.stages) total_s += st.max_time_s;

  // Time series at every stage check of the vibrate and rest stages, t from the vibration start.
  std::vector<db::SimulationSeries> series = {{"packing_density_a", {}, {}},       {"packing_density_b", {}, {}},
                                              {"packing_density_c", {}, {}},       {"packing_density_bulk_eq8", {}, {}},
                                              {"packing_fraction_peer", {}, {}},   {"kinetic_energy_j", {}, {}}};
  double t_origin = cNaN;
  // The bed at the rest stage's last check, for the container correction (wall_layer.hpp).
  sim::RadialProfile profile;
  std::optional<sim::BulkDensityResult> rest_bulk;
  const double d_mean = bed.bed.d_mean_m;
  const auto wall0 = std::chrono::steady_clock::now();
  sim::RunOptions ro{dir, ctx.threads, {}};
  ro.on_check = [&](const sim::Simulation& s, const sim::StageCheck& c) {
    if (std::isnan(t_origin)) t_origin = c.stage_start_s;
    const double t = s.time_s() - t_origin;
    const sim::Measurements m = sim::measure_bed(s, spec, c.mean_diameter_m);
    if (c.stage_index + 1 == spec.stages.size()) {
      profile = sim::measure_radial_profile(s, spec, cWallLayerDiameters * d_mean, cProfileShellDiameters * d_mean);
      rest_bulk = m.bulk;
    }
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

  db::SimulationRecord r = detail::run_record(q.kind, run.content_hash, run.scene_text, ctx, o, rep, bed.bed, dir);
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
  // Which drive moved the walls (1: the measured series, drive.hpp; 0: the fitted sines), and
  // the series drive's low-pass cut-off in multiples of f.
  r.results.push_back({"drive_series", o.drive == Drive::series ? 1.0 : 0.0, ""});
  if (o.drive == Drive::series) r.results.push_back({"drive_lowpass_harmonics", o.lowpass_harmonics, ""});
  // The stroboscopic series of the vibrate stage (once per cycle at the strobe phase, t from the
  // vibration start) and how the stage ended: the stop rule (settled) or the cap.
  const sim::StageReport& vib = rep.stages.front();
  db::SimulationSeries strobe_bulk{cStrobeBulkSeries, {}, {}}, strobe_bulk_u{"strobe_packing_density_bulk_eq8_u", {}, {}};
  std::array<db::SimulationSeries, 3> strobe_slab{{{"strobe_packing_density_a", {}, {}},
                                                    {"strobe_packing_density_b", {}, {}},
                                                    {"strobe_packing_density_c", {}, {}}}};
  for (const sim::StrobeSample& smp : vib.strobe) {
    strobe_bulk.t_s.push_back(smp.stage_time_s);
    strobe_bulk.values.push_back(smp.bed.bulk ? smp.bed.bulk->packing_density : cNaN);
    strobe_bulk_u.t_s.push_back(smp.stage_time_s);
    strobe_bulk_u.values.push_back(smp.bed.bulk ? smp.bed.bulk->standard_uncertainty : cNaN);
    for (std::size_t i = 0; i < 3; ++i) {
      const bool ok = i < smp.bed.slabs.size() && smp.bed.slab_below_surface[i];
      strobe_slab[i].t_s.push_back(smp.stage_time_s);
      strobe_slab[i].values.push_back(ok ? smp.bed.slabs[i].packing_fraction : cNaN);
    }
  }
  double f_min = q.axes.front().frequency_hz;
  for (const TwinAxis& a : q.axes) f_min = std::min(f_min, a.frequency_hz);
  r.results.push_back({"vibrated_s", vib.end_time_s - vib.start_time_s, "s"});
  r.results.push_back({"vibrated_cycles", (vib.end_time_s - vib.start_time_s) * f_min, ""});
  r.results.push_back({"strobe_samples", static_cast<double>(vib.strobe.size()), ""});
  r.results.push_back({"converged", vib.settled ? 1.0 : 0.0, ""});  // the stop rule ended it, not the cap
  r.results.push_back({"settle_statistic", vib.settle_statistic, ""});
  r.results.push_back({"settle_window_cycles", spec.stages.front().settle_window_cycles, ""});
  r.results.push_back({"settle_tolerance", spec.stages.front().settle_tolerance, ""});
  container_correction(r, bed.bed, profile, rest_bulk);
  series.push_back(std::move(strobe_bulk));
  series.push_back(std::move(strobe_bulk_u));
  for (auto& x : strobe_slab) series.push_back(std::move(x));
  r.series = std::move(series);
  if (rep.peak_overlap_over_radius > 0.1) {
    spdlog::warn("twin run: largest overlap {:.3f} r: the softened modulus is at its limit; use a smaller time step",
                 rep.peak_overlap_over_radius);
  }
  return r;
}

std::int64_t store_run(db::Connection& conn, db::SimulationRecord& r) {
  r.id = db::insert_simulation(conn, r);
  return r.id;
}

TwinRunOutcome run_twin(db::Connection& conn, const TwinContext& ctx, const SettledBedHandle& bed,
                        const TwinOptions& o, const TwinRunRequest& q, const TwinProgress& progress) {
  const PreparedRun run = prepare_run(ctx, bed, o, q);
  if (std::optional<TwinRunOutcome> stored = find_stored_run(conn, run)) return std::move(*stored);
  TwinRunOutcome out;
  out.record = simulate_run(ctx, bed, o, run, progress);
  out.simulation_id = store_run(conn, out.record);
  return out;
}

}  // namespace rigtwin::twin
