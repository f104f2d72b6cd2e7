// The stage runner and the bed measurements (see build.hpp).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>

#include "rigtwin/model/compaction_law.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/output.hpp"
#include "vtk_frames.hpp"

namespace rigtwin::sim {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The stage's motion law with its times moved from "after the stage start" to absolute time.
ContainerMotion shifted(const ContainerMotion& m, double t0) {
  ContainerMotion out = m;
  for (AxisMotion& a : out.axes) {
    if (auto* s = std::get_if<SineMotion>(&a)) s->start_s += t0;
    if (auto* o = std::get_if<OneMinusCosMotion>(&a)) o->start_s += t0;
    if (auto* q = std::get_if<SampledMotion>(&a)) {
      for (double& t : q->times_s) t += t0;
    }
  }
  return out;
}

double peer_phi(const Simulation& sim, const SceneSpec& s, double dmean) {
  const SphereArrays a = sphere_arrays(sim.particles());
  const double floor = s.container.floor_z_m + detail::wall_displacement(sim, "floor").z;
  const double d = s.measure.peer_diameter_m > 0.0 ? s.measure.peer_diameter_m : dmean;
  return peer_packing_fraction(a.span(), 0.5 * s.container.diameter_m, floor, d).packing_fraction;
}

std::array<std::array<double, 2>, 3> dump_box(const SceneSpec& s, const ParticleStore& p) {
  const double rc = 0.5 * s.container.diameter_m;
  const double pad = 2.0 * p.max_radius();
  double ztop = s.container.floor_z_m + s.container.height_m;
  for (const Vec3& x : p.positions()) ztop = std::max(ztop, x.z + pad);
  return {{{-rc - pad, rc + pad}, {-rc - pad, rc + pad}, {s.container.floor_z_m - pad, ztop}}};
}

bool has_strobe(const SceneSpec& s) {
  return std::any_of(s.stages.begin(), s.stages.end(), [](const StageSpec& st) {
    return st.kind == StageSpec::Kind::vibrate && st.strobe_period_s > 0.0;
  });
}

// strobe.csv: one row per stroboscopic sample (issue 14). NaN where not measurable.
std::vector<std::string> strobe_columns(const SceneSpec& s) {
  std::vector<std::string> c{"t_s", "stage", "cycle", "packing_density_bulk_eq8", "packing_density_bulk_eq8_u",
                             "bed_height_m", "packing_fraction_peer", "coordination_number"};
  for (std::size_t i = 0; i < s.measure.slab_heights_m.size(); ++i) c.push_back("packing_fraction_slab_" + std::to_string(i));
  return c;
}
void write_strobe_row(CsvSeriesWriter& w, std::size_t stage, double cycle, const StrobeSample& smp) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const Measurements& m = smp.bed;
  std::vector<double> row{smp.t_s,
                          static_cast<double>(stage),
                          cycle,
                          m.bulk ? m.bulk->packing_density : nan,
                          m.bulk ? m.bulk->standard_uncertainty : nan,
                          m.bulk ? m.bulk->mean_height_m : nan,
                          m.peer ? m.peer->packing_fraction : nan,
                          m.coordination_number};
  const std::size_t slabs = w.columns().size() - row.size();
  for (std::size_t i = 0; i < slabs; ++i) {
    row.push_back(i < m.slabs.size() && m.slab_below_surface[i] ? m.slabs[i].packing_fraction : nan);
  }
  w.row(row);
}

}  // namespace

Measurements measure_bed(const Simulation& sim, const SceneSpec& s, double dmean) {
  Measurements m;
  const SphereArrays a = sphere_arrays(sim.particles());
  if (a.r.empty()) return m;
  const Vec3 side = detail::wall_displacement(sim, "side");
  const double floor = s.container.floor_z_m + detail::wall_displacement(sim, "floor").z;
  const double rc = 0.5 * s.container.diameter_m;
  const double thick = s.measure.slab_thickness_m > 0.0 ? s.measure.slab_thickness_m : 3.0 * dmean;
  const double margin = s.measure.wall_margin_m > 0.0 ? s.measure.wall_margin_m : 3.0 * dmean;
  const double d_peer = s.measure.peer_diameter_m > 0.0 ? s.measure.peer_diameter_m : dmean;
  const PeerRegionResult peer = peer_packing_fraction(a.span(), rc, floor, d_peer);
  m.surface_z_m = peer.surface_z_m;
  if (s.measure.peer_region) m.peer = peer;
  std::vector<SlabSpec> slabs;
  for (const double h : s.measure.slab_heights_m) slabs.push_back({h, thick});
  if (!slabs.empty() && rc - margin > 0.0) {
    m.slabs = slab_packing_fractions(a.span(), slabs, floor, rc - margin, side.x, side.y);
    for (const SlabResult& r : m.slabs) m.slab_below_surface.push_back(r.region.z_hi_m <= peer.surface_z_m);
  }
  if (s.measure.bulk_eq8) {
    BedHeightProbe probe{rc, floor, s.measure.probe_radius_m > 0.0 ? s.measure.probe_radius_m : dmean, 10, 0.0,
                         side.x, side.y};
    if (probe.probe_radius_m < rc) {
      // A gauge point with no particle under it (a bed thrown up or holed) makes Eq. 8
      // meaningless: the bulk density is then not measurable rather than an error of the run.
      const std::vector<double> h = bed_heights(a.span(), probe);
      if (std::all_of(h.begin(), h.end(), [](double x) { return x > 0.0; })) {
        m.bulk = bulk_density_eq8(a.span(), sim.particles().masses(), probe);
      }
    }
  }
  // Coordination from the engine's live contacts (pairs only; walls excluded).
  const auto contacts = sim.contacts();
  std::unordered_map<std::int64_t, std::uint32_t> index;
  const auto ids = sim.particles().ids();
  for (std::size_t i = 0; i < ids.size(); ++i) index.emplace(ids[i], static_cast<std::uint32_t>(i));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const ContactRecord& c : contacts) {
    if (c.id_j < 0 || c.wall >= 0) continue;
    pairs.emplace_back(index.at(c.id_i), index.at(c.id_j));
  }
  m.coordination_number = coordination_number(pairs, ids.size());
  if (peer.region.z_hi_m > peer.region.z_lo_m) {
    m.coordination_number_interior = coordination_number_in_region(a.span(), pairs, peer.region);
  }
  return m;
}

RadialProfile measure_radial_profile(const Simulation& sim, const SceneSpec& s, double layer_m, double shell_width_m) {
  const SphereArrays a = sphere_arrays(sim.particles());
  const double rc = 0.5 * s.container.diameter_m;
  if (a.r.empty()) return RadialProfile{rc, shell_width_m, 0.0, 0.0, {}};
  const Vec3 side = detail::wall_displacement(sim, "side");
  const double floor = s.container.floor_z_m + detail::wall_displacement(sim, "floor").z;
  std::vector<double> zs(a.z.begin(), a.z.end());
  const auto k = std::min(zs.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(zs.size())));
  std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(k), zs.end());
  const double z_lo = floor + layer_m, z_hi = zs[k] - layer_m;
  if (!(z_hi > z_lo) || !(rc > layer_m)) return RadialProfile{rc, shell_width_m, z_lo, z_hi, {}};
  RadialProfile p = radial_profile(a.span(), rc, shell_width_m, z_lo, z_hi, side.x, side.y);
  p.column_radius_m = rc - layer_m;
  double top = floor;
  for (std::size_t i = 0; i < a.r.size(); ++i) top = std::max(top, a.z[i] + a.r[i]);
  p.column_solid_m3 = solid_volume_in_region(a.span(), CylinderRegion{p.column_radius_m, floor, top, side.x, side.y});
  return p;
}

RunReport run_scene(const SceneSpec& s, const RunOptions& opts) {
  const auto wall0 = std::chrono::steady_clock::now();
  BuiltScene b = build_scene(s);
  if (opts.threads > 0) b.config.threads = opts.threads;
  RunReport rep;
  rep.scene_name = s.name;
  rep.notes = b.notes;
  for (const std::string& n : b.notes) spdlog::info("{}", n);
  const bool write = !opts.out_dir.empty();
  std::optional<CsvSeriesWriter> series;
  std::optional<DumpWriter> dump;
  std::optional<CsvSeriesWriter> strobe_csv;
  std::optional<detail::VtkFrames> vtk;
  if (write) {
    std::error_code ec;
    std::filesystem::create_directories(opts.out_dir, ec);
    if (ec) throw InputError(opts.out_dir.string(), "cannot create the output folder: " + ec.message());
    if (s.output.series_csv) {
      series.emplace(opts.out_dir / "series.csv",
                     std::vector<std::string>{"t_s", "stage", "kinetic_energy_j", "rotational_energy_j", "pair_contacts",
                                              "wall_contacts", "coordination_number", "max_overlap_over_radius",
                                              "packing_fraction_peer", "container_dx_m", "container_dy_m", "container_dz_m"});
      rep.files.push_back(opts.out_dir / "series.csv");
    }
    if (has_strobe(s)) {
      strobe_csv.emplace(opts.out_dir / "strobe.csv", strobe_columns(s));
      rep.files.push_back(opts.out_dir / "strobe.csv");
    }
    if (s.output.dump) {
      dump.emplace(opts.out_dir / "dump.lammpstrj");
      rep.files.push_back(opts.out_dir / "dump.lammpstrj");
    }
    if (s.output.vtk) vtk.emplace(opts.out_dir, s);
  }

  std::optional<Simulation> sim;
  const std::int64_t step_start = b.restart ? b.restart->step : 0;
  double next_series = -1.0, next_dump = -1.0, next_vtk = -1.0;
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    const StageSpec& st = s.stages[k];
    const double t0 = sim ? sim->time_s() : (b.restart ? b.restart->time_s : 0.0);
    EngineConfig cfg = b.config;
    cfg.motion = st.kind == StageSpec::Kind::vibrate ? shifted(st.motion, t0) : ContainerMotion{};
    if (!sim) {
      if (b.restart) {
        sim.emplace(resume(*b.restart, cfg, s.insertion.zero_velocities || st.zero_velocities));
      } else {
        ParticleStore p = std::move(b.particles);
        if (st.zero_velocities) {
          for (Vec3& v : p.velocities()) v = {};
          for (Vec3& w : p.angular_velocities()) w = {};
        }
        sim.emplace(std::move(cfg), std::move(p));
      }
      rep.dt_s = sim->dt_s();
      rep.dt_reason = sim->dt_reason();
      rep.physics = sim->physics_terms();
      spdlog::info("time step {} s: {}", rep.dt_s, rep.dt_reason);
      for (const PhysicsTerm& t : rep.physics) {
        spdlog::info("{} = {} ({}): {}", t.name, t.model, t.active ? "active" : "skipped", t.reason);
      }
      next_series = next_dump = next_vtk = sim->time_s();
    } else {
      // A new motion law: continue from the current state (contact history kept unless the
      // stage starts from positions only).
      const Checkpoint c = make_checkpoint(*sim, s.name, s.stages[k - 1].name);
      sim.emplace(resume(c, std::move(cfg), st.zero_velocities));
    }
    const double dt = sim->dt_s();
    const auto check_steps = std::max<std::int64_t>(1, std::llround(st.check_interval_s / dt));
    const auto max_steps = std::max<std::int64_t>(1, std::llround(st.max_time_s / dt));
    const auto min_steps = std::llround(st.min_time_s / dt);
    const std::int64_t stage_step0 = sim->step_count();
    StageReport sr;
    sr.name = st.name;
    sr.kind = std::string(to_string(st.kind));
    sr.start_time_s = sim->time_s();
    sr.stop_reason = "max_time_s " + fmt(st.max_time_s) + " s reached";
    const double period = st.cycles > 0.0 ? st.max_time_s / st.cycles : 0.0;
    std::vector<std::pair<double, double>> phi_history;
    // Stroboscopic samples at stage steps round((first + n period) / dt), n = 0, 1, ... (issue 14).
    const bool strobe = st.kind == StageSpec::Kind::vibrate && st.strobe_period_s > 0.0;
    std::int64_t strobe_n = 0;
    const auto strobe_step = [&](std::int64_t n) -> std::int64_t {
      return std::llround((st.strobe_first_s + static_cast<double>(n) * st.strobe_period_s) / dt);
    };
    if (strobe) {
      while (strobe_step(strobe_n) < 1) ++strobe_n;  // the state at the stage start is the previous stage's
    }
    std::vector<double> strobe_bulk;
    std::int64_t done = 0;
    std::int64_t next_check = check_steps;
    spdlog::info("stage {} '{}' ({}): up to {} steps", k, st.name, sr.kind, max_steps);
    while (done < max_steps) {
      std::int64_t target = std::min(next_check, max_steps);
      if (strobe) target = std::min(target, strobe_step(strobe_n));
      sim->step(target - done);
      done = target;
      const double t = sim->time_s();
      if (strobe && done == strobe_step(strobe_n)) {
        ++strobe_n;
        StrobeSample& smp = sr.strobe.emplace_back(StrobeSample{t, t - sr.start_time_s, measure_bed(*sim, s, b.mean_diameter_m)});
        strobe_bulk.push_back(smp.bed.bulk ? smp.bed.bulk->packing_density : std::numeric_limits<double>::quiet_NaN());
        if (strobe_csv) write_strobe_row(*strobe_csv, k, static_cast<double>(sr.strobe.size() - 1), smp);
        if (st.settle_window_cycles > 0.0 && done >= min_steps) {
          // model::compaction_settled: the drift of the mean between the last two windows of W
          // strobe readings in units of their scatter. A reading that is not measurable (NaN: the
          // bed thrown up) in the last 2W keeps the stage going.
          const auto w = static_cast<std::size_t>(std::llround(st.settle_window_cycles));
          if (strobe_bulk.size() >= 2 * w) {
            const auto last = std::span<const double>(strobe_bulk).last(2 * w);
            if (std::all_of(last.begin(), last.end(), [](double x) { return std::isfinite(x); })) {
              const model::CompactionSettled c = model::compaction_settled(last, w, st.settle_tolerance);
              sr.settle_statistic = c.statistic;
              if (c.settled) {
                sr.settled = true;
                sr.stop_reason = "settled: the Eq. 8 density of the last " + fmt(st.settle_window_cycles) +
                                 " strobe cycles moved by " + fmt(c.mean_change) + " against the " +
                                 fmt(st.settle_window_cycles) + " before, " + fmt(c.statistic) + " <= " +
                                 fmt(st.settle_tolerance) + " of their scatter";
                break;
              }
            }
          }
        }
      }
      if (done != next_check && done != max_steps) continue;  // a strobe between two checks
      next_check = done + check_steps;
      const KineticEnergy ke = sim->kinetic_energy();
      const bool series_due = series && t >= next_series - 0.5 * dt;
      const bool want_phi = series_due || st.density_tolerance > 0.0;
      const double phi = want_phi ? peer_phi(*sim, s, b.mean_diameter_m) : std::numeric_limits<double>::quiet_NaN();
      if (series_due) {
        const Vec3 d = sim->config().motion.displacement(t);
        const double np = static_cast<double>(sim->particles().size());
        series->row({t, static_cast<double>(k), ke.total_j(), ke.rotational_j, static_cast<double>(sim->contact_count()),
                     static_cast<double>(sim->wall_contact_count()),
                     np > 0 ? 2.0 * static_cast<double>(sim->contact_count()) / np : 0.0, sim->max_overlap_ratio(), phi,
                     d.x, d.y, d.z});
        next_series = t + s.output.series_interval_s;
      }
      if (dump && s.output.dump_interval_s > 0.0 && t >= next_dump - 0.5 * dt) {
        dump->write(make_dump_frame(sim->particles(), sim->step_count(), dump_box(s, sim->particles()), sim->time_s()));
        next_dump = t + s.output.dump_interval_s;
      }
      if (vtk && s.output.vtk_interval_s > 0.0 && t >= next_vtk - 0.5 * dt) {
        vtk->frame(*sim);
        next_vtk = t + s.output.vtk_interval_s;
      }
      if (opts.on_check) opts.on_check(*sim, StageCheck{k, &st, sr.start_time_s, done, max_steps, b.mean_diameter_m});
      if (done < min_steps) continue;
      if (st.kind == StageSpec::Kind::settle && st.kinetic_energy_below_j > 0.0 && ke.total_j() < st.kinetic_energy_below_j) {
        sr.stop_reason = "kinetic energy " + fmt(ke.total_j()) + " J < " + fmt(st.kinetic_energy_below_j) + " J";
        break;
      }
      if (st.kind == StageSpec::Kind::vibrate && st.density_tolerance > 0.0 && std::isfinite(phi)) {
        phi_history.emplace_back(t, phi);
        const double window = st.density_window_cycles * period;
        const double tw = t - window;
        if (tw >= sr.start_time_s) {
          // Value one window ago (latest sample at or before tw).
          auto it = std::upper_bound(phi_history.begin(), phi_history.end(), std::make_pair(tw, std::numeric_limits<double>::infinity()));
          if (it != phi_history.begin()) {
            const double before = std::prev(it)->second;
            if (std::abs(phi - before) < st.density_tolerance) {
              sr.stop_reason = "packing fraction changed by " + fmt(std::abs(phi - before)) + " < " +
                               fmt(st.density_tolerance) + " over " + fmt(st.density_window_cycles) + " cycles";
              break;
            }
          }
        }
      }
    }
    if (sr.settled) {
      // Stopped early: fade the motion out over one strobe period (motion.hpp, fade_start_s) so
      // the walls come to rest with position and velocity continuous, instead of jumping back to
      // zero displacement in the next stage.
      EngineConfig faded = sim->config();
      faded.motion.fade_start_s = sim->time_s();
      faded.motion.fade_length_s = st.strobe_period_s;
      const Checkpoint c = make_checkpoint(*sim, s.name, st.name);
      sim.emplace(resume(c, std::move(faded), false));
      sim->step(std::max<std::int64_t>(1, std::llround(st.strobe_period_s / dt)));
    }
    done = sim->step_count() - stage_step0;
    sr.steps = done;
    sr.end_time_s = sim->time_s();
    sr.kinetic_energy_j = sim->kinetic_energy().total_j();
    sr.packing_fraction = peer_phi(*sim, s, b.mean_diameter_m);
    spdlog::info("stage {} '{}' ended at t = {} s after {} steps: {}", k, st.name, sr.end_time_s, done, sr.stop_reason);
    if (write && !st.checkpoint.empty()) {
      const auto path = opts.out_dir / st.checkpoint;
      write_checkpoint(path, make_checkpoint(*sim, s.name, st.name));
      rep.files.push_back(path);
    }
    rep.stages.push_back(sr);
  }

  rep.measurements = measure_bed(*sim, s, b.mean_diameter_m);
  if (write) {
    if (dump) dump->write(make_dump_frame(sim->particles(), sim->step_count(), dump_box(s, sim->particles()), sim->time_s()));
    if (vtk) {
      for (const auto& f : vtk->final(*sim)) rep.files.push_back(f);
    }
    if (s.output.final_state_csv) {
      write_particle_state_csv(opts.out_dir / "particles_final.csv", sim->particles());
      rep.files.push_back(opts.out_dir / "particles_final.csv");
    }
  }
  if (opts.on_finish) opts.on_finish(*sim);
  rep.particles = sim->particles().size();
  rep.steps = sim->step_count() - step_start;
  rep.simulated_time_s = sim->time_s() - (b.restart ? b.restart->time_s : 0.0);
  rep.threads = sim->threads();
  rep.kinetic_energy_j = sim->kinetic_energy().total_j();
  rep.max_overlap_over_radius = sim->max_overlap_ratio();
  rep.peak_overlap_over_radius = sim->peak_overlap_ratio();
  rep.particles_lost = sim->particles_lost();
  rep.memory_bytes = sim->memory_bytes();
  rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rep.particle_steps_per_s = rep.wall_time_s > 0.0
                                 ? static_cast<double>(rep.particles) * static_cast<double>(rep.steps) / rep.wall_time_s
                                 : 0.0;
  return rep;
}

}  // namespace rigtwin::sim
