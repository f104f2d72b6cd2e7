// `rigtwin sim run SCENE [--json] [--out DIR] [--threads N]` and `rigtwin sim check SCENE`: the
// embedded DEM core (sim/). `run` builds the scene, runs its stages and prints a summary (with
// --json: steps, times, particle-steps per second, the time step and why, the physics terms
// active and skipped, final kinetic energy, max overlap / radius, particles lost and the
// measurements, every key with its unit). `check` parses and validates only. A bad scene is an
// InputError naming "file:line: key.path" (exit 2); an unstable run exits 1 naming the step and a
// time step to try.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "cli_util.hpp"
#include "commands.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"
#include "twin_cli.hpp"

namespace rigtwin::app {
namespace {

struct SimArgs {
  std::string scene;
  std::string out;
  std::string threads;
  bool json = false;
};

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json region_json(const sim::CylinderRegion& r) {
  return {{"radius_m", r.radius_m}, {"z_lo_m", r.z_lo_m}, {"z_hi_m", r.z_hi_m}};
}

nlohmann::json report_json(const sim::RunReport& r) {
  nlohmann::json j;
  j["scene"] = r.scene_name;
  j["particles"] = r.particles;
  j["steps"] = r.steps;
  j["simulated_time_s"] = r.simulated_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["particle_steps_per_s"] = r.particle_steps_per_s;
  j["dt_s"] = r.dt_s;
  j["dt_reason"] = r.dt_reason;
  j["threads"] = r.threads;
  nlohmann::json active = nlohmann::json::array(), skipped = nlohmann::json::array();
  for (const auto& t : r.physics) {
    (t.active ? active : skipped).push_back({{"term", t.name}, {"model", t.model}, {"reason", t.reason}});
  }
  j["physics_active"] = active;
  j["physics_skipped"] = skipped;
  j["kinetic_energy_j"] = r.kinetic_energy_j;
  j["max_overlap_over_radius"] = r.max_overlap_over_radius;
  j["peak_overlap_over_radius"] = r.peak_overlap_over_radius;
  j["particles_lost"] = r.particles_lost;
  j["memory_bytes"] = r.memory_bytes;
  j["memory_bytes_per_particle"] = r.particles ? static_cast<double>(r.memory_bytes) / static_cast<double>(r.particles) : 0.0;
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages) {
    stages.push_back({{"name", s.name},
                      {"kind", s.kind},
                      {"steps", s.steps},
                      {"start_time_s", s.start_time_s},
                      {"end_time_s", s.end_time_s},
                      {"stop_reason", s.stop_reason},
                      {"kinetic_energy_j", s.kinetic_energy_j},
                      {"packing_fraction_peer", number_or_null(s.packing_fraction)}});
  }
  j["stages"] = stages;
  const sim::Measurements& m = r.measurements;
  nlohmann::json meas;
  nlohmann::json slabs = nlohmann::json::array();
  for (std::size_t k = 0; k < m.slabs.size(); ++k) {
    const auto& s = m.slabs[k];
    slabs.push_back({{"centre_above_floor_m", s.spec.centre_above_floor_m},
                     {"thickness_m", s.spec.thickness_m},
                     {"region", region_json(s.region)},
                     {"packing_fraction", s.packing_fraction},
                     {"below_surface", k < m.slab_below_surface.size() && m.slab_below_surface[k]}});
  }
  meas["slabs"] = slabs;
  meas["surface_z_m"] = m.surface_z_m;
  if (m.peer) {
    meas["peer_region"] = {{"region", region_json(m.peer->region)},
                           {"packing_fraction", number_or_null(m.peer->packing_fraction)},
                           {"centre_count_fraction", number_or_null(m.peer->centre_count_fraction)},
                           {"bulk_fraction_to_surface", m.peer->bulk_fraction}};
  }
  if (m.bulk) {
    meas["bulk_eq8"] = {{"packing_density", m.bulk->packing_density},
                        {"standard_uncertainty", m.bulk->standard_uncertainty},
                        {"mean_height_m", m.bulk->mean_height_m},
                        {"heights_m", m.bulk->heights_m},
                        {"powder_mass_kg", m.bulk->powder_mass_kg}};
  }
  meas["coordination_number"] = m.coordination_number;
  meas["coordination_number_interior"] = m.coordination_number_interior;
  j["measurements"] = meas;
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : r.files) files.push_back(f.string());
  j["files"] = files;
  j["notes"] = r.notes;
  return j;
}

void print_text(const sim::RunReport& r) {
  fmt::print("scene: {}\n", r.scene_name);
  fmt::print("particles: {}  steps: {}  simulated: {:.6g} s  wall: {:.3f} s  {:.3g} particle-steps/s ({} thread{})\n",
             r.particles, r.steps, r.simulated_time_s, r.wall_time_s, r.particle_steps_per_s, r.threads,
             r.threads == 1 ? "" : "s");
  fmt::print("dt: {:.4g} s ({})\n", r.dt_s, r.dt_reason);
  for (const auto& t : r.physics) fmt::print("  {:<11} {:<26} {}: {}\n", t.name, t.model, t.active ? "active" : "skipped", t.reason);
  for (const auto& s : r.stages) {
    fmt::print("stage {} ({}): {} steps, t {:.6g} -> {:.6g} s: {}\n", s.name, s.kind, s.steps, s.start_time_s, s.end_time_s,
               s.stop_reason);
  }
  fmt::print("kinetic energy: {:.4g} J  max overlap/radius: {:.4g} at the end, {:.4g} at the peak  particles lost: {}\n",
             r.kinetic_energy_j, r.max_overlap_over_radius, r.peak_overlap_over_radius, r.particles_lost);
  const auto& m = r.measurements;
  for (std::size_t k = 0; k < m.slabs.size(); ++k) {
    fmt::print("slab at {:.4g} mm: packing fraction {:.4f}{}\n", 1e3 * m.slabs[k].spec.centre_above_floor_m,
               m.slabs[k].packing_fraction, m.slab_below_surface[k] ? "" : " (reaches above the bed surface)");
  }
  if (m.peer) fmt::print("peer region (phi.py): packing fraction {:.4f}\n", m.peer->packing_fraction);
  if (m.bulk) fmt::print("Eq. 8 bulk: packing density {:.4f} (H = {:.4g} mm)\n", m.bulk->packing_density, 1e3 * m.bulk->mean_height_m);
  fmt::print("coordination number: {:.3f} (interior {:.3f})\n", m.coordination_number, m.coordination_number_interior);
}

void run(const SimArgs& a) {
  const sim::SceneSpec scene = sim::load_scene(a.scene);
  sim::RunOptions opts;
  opts.out_dir = a.out;
  if (!a.threads.empty()) {
    const double t = require_positive(parse_number(a.threads, "--threads"), "--threads");
    if (t != std::floor(t) || t > 1024) throw InputError("--threads", "expected a whole number 1..1024, got " + a.threads);
    opts.threads = static_cast<int>(t);
  }
  // Progress on stderr with the time left, as sweeps and twin runs show it: the fraction of the
  // stages' planned simulated time (each stage's max_time_s; one that ends early makes it jump).
  ProgressLine line(fmt::format("sim '{}'", scene.name));
  double planned_s = 0.0;
  for (const auto& st : scene.stages) planned_s += st.max_time_s;
  const auto wall0 = std::chrono::steady_clock::now();
  opts.on_check = [&](const sim::Simulation& s, const sim::StageCheck& c) {
    double before_s = 0.0;
    for (std::size_t j = 0; j < c.stage_index; ++j) before_s += scene.stages[j].max_time_s;
    const double done_s = before_s + static_cast<double>(c.steps_done) * s.dt_s();
    const double fraction = planned_s > 0.0 ? std::min(1.0, done_s / planned_s) : 0.0;
    line.update(fraction, std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
                fmt::format("stage {}/{} '{}'", c.stage_index + 1, scene.stages.size(), c.stage->name));
  };
  const sim::RunReport r = sim::run_scene(scene, opts);
  if (a.json) {
    print_json(report_json(r));
  } else {
    print_text(r);
  }
  if (r.particles_lost > 0) spdlog::warn("{} particles left the container", r.particles_lost);
}

void check(const SimArgs& a) {
  const sim::SceneSpec s = sim::load_scene(a.scene);
  if (a.json) {
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& st : s.stages) stages.push_back({{"name", st.name}, {"kind", std::string(sim::to_string(st.kind))}, {"max_time_s", st.max_time_s}});
    print_json({{"scene", s.name},
                {"valid", true},
                {"materials", s.materials.size()},
                {"insertion", std::string(sim::to_string(s.insertion.method))},
                {"stages", stages}});
  } else {
    fmt::print("{}: valid scene '{}' ({} material(s), insertion {}, {} stage(s))\n", a.scene, s.name, s.materials.size(),
               sim::to_string(s.insertion.method), s.stages.size());
  }
}

}  // namespace

void add_sim_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("sim", "the embedded DEM core: run or check a scene file (docs/scenes.md)");
  cmd->require_subcommand(1);
  auto args = std::make_shared<SimArgs>();

  auto* r = cmd->add_subcommand("run", "run a scene's stages and print the summary");
  r->add_option("scene", args->scene, "scene file (TOML)")->required();
  r->add_option("--out", args->out, "output folder (series.csv, dump, VTK, checkpoints)");
  r->add_option("--threads", args->threads, "OpenMP threads (overrides engine.threads)");
  r->add_flag("--json", args->json, "print the summary as JSON");
  r->callback([args] { run(*args); });

  auto* c = cmd->add_subcommand("check", "parse and validate a scene file without running it");
  c->add_option("scene", args->scene, "scene file (TOML)")->required();
  c->add_flag("--json", args->json, "print the result as JSON");
  c->callback([args] { check(*args); });
}

}  // namespace rigtwin::app
