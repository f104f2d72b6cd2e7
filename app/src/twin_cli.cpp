// The twin commands' shared flags, error names, progress line and run JSON (see twin_cli.hpp).
#include "twin_cli.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"
#include "rigtwin/sim/scene.hpp"
#include "rigtwin/twin/drive.hpp"
#include "rigtwin/twin/error.hpp"
#include "version.hpp"

namespace rigtwin::app {

void add_twin_size_options(CLI::App* cmd, TwinCliArgs& a) {
  cmd->add_option("--scene", a.scene, "base scene (TOML): its first material, contact model and fixed time step "
                                      "replace the defaults");
  cmd->add_option("--particles", a.particles, "about this many particles in the scaled bed (the container never "
                                              "drops below 20 particle radii)")
      ->capture_default_str()->check(CLI::Range(50, 200000));
  cmd->add_option("--cycles", a.cycles, "cap on the vibration in periods of the lowest frequency (+1 period of ramp "
                                        "in, +1 out); it stops earlier once settled")
      ->capture_default_str()->check(CLI::Range(1.0, 100000.0));
  cmd->add_option("--max-vibration-s", a.max_vibration_s, "cap on the simulated vibration time (s)")
      ->capture_default_str()->check(CLI::Range(0.001, 1000.0));
  cmd->add_option("--settle-window-cycles", a.settle_window_cycles,
                  "stop rule: compare the mean stroboscopic Eq. 8 density of the last two windows of this many "
                  "cycles (0: vibrate to the cap)")
      ->capture_default_str()->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--settle-tolerance", a.settle_tolerance,
                  "stop rule: settled when the two windows' means differ by at most this many times the readings' "
                  "scatter")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--dt-s", a.dt_s, "time step (s), or auto: the smallest particle falling from the top of the "
                                    "insertion moves 0.044 of its radius per step; the modulus is softened to 0.25 "
                                    "Rayleigh times at the step")
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "seed of the particle sizes and insertion")->capture_default_str();
}

void add_twin_drive_option(CLI::App* cmd, TwinCliArgs& a) {
  cmd->add_option("--drive", a.drive, "what moves the walls: sine (the fitted A, f, phi of each moving axis) or "
                                      "series (its measured displacement, low-pass filtered at 5 f and replayed: "
                                      "harmonics and beats kept)")
      ->capture_default_str();
  cmd->add_option("--container-correction", a.container_correction,
                  "the prediction mapped onto the real container (wall-layer: the twin's looser layers at its side "
                  "wall, floor and surface keep their thickness in diameters, docs/twin.md) or not (none); the raw "
                  "value is stored and printed either way")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "wall-layer"}));
}

twin::TwinOptions make_twin_options(const TwinCliArgs& a) {
  twin::TwinOptions o;
  o.target_particles = a.particles;
  o.max_particles = std::max<std::int64_t>(20000, 4 * a.particles);
  o.cycles = a.cycles;
  if (a.dt_s != "auto") {
    const std::optional<double> dt = model::parse_finite_number(a.dt_s);
    if (!dt || *dt < 1e-9 || *dt > 1e-3) {
      throw InputError("--dt-s", fmt::format("a time step in seconds between 1e-9 and 1e-3, or auto; got '{}'", a.dt_s));
    }
    o.dt_s = *dt;
  }
  o.max_vibration_s = a.max_vibration_s;
  o.seed = a.seed;
  try {
    o.drive = twin::drive_from_string(a.drive);
  } catch (const rigtwin::twin::TwinError& e) {
    throw InputError("--drive", e.message());
  }
  o.container_correction =
      a.container_correction == "none" ? twin::ContainerCorrection::none : twin::ContainerCorrection::wall_layer;
  if (a.settle_window_cycles != 0.0 &&
      (a.settle_window_cycles < 2.0 || a.settle_window_cycles != std::floor(a.settle_window_cycles))) {
    throw InputError("--settle-window-cycles", fmt::format("a whole number of cycles >= 2 (or 0 for no stop rule), "
                                                           "got {:g}", a.settle_window_cycles));
  }
  if (a.settle_window_cycles > 0.0 && !(a.settle_tolerance > 0.0)) {
    throw InputError("--settle-tolerance", "must be > 0 when the stop rule is on (--settle-window-cycles > 0)");
  }
  o.settle_window_cycles = a.settle_window_cycles;
  o.settle_tolerance = a.settle_tolerance;
  if (!a.scene.empty()) {
    try {
      o.base = sim::load_scene(a.scene);
    } catch (const InputError& e) {
      throw InputError("--scene", e.what());
    }
  }
  return o;
}

twin::TwinContext make_twin_context(const std::string& db_file, int threads) {
  twin::TwinContext c;
  c.base_dir = std::filesystem::absolute(db_file).parent_path();
  c.code_version = code_version();
  c.threads = threads;
  return c;
}

FlagNames twin_flag_names() {
  return {{"experiment", "--experiment"}, {"vibration", "--experiment"}, {"base scene", "--scene"},
          {"bed size", "--particles"}, {"stop rule", "--cycles"}, {"replicas", "--replicas"},
          {"duration", "--duration-s"}, {"drive", "--drive"}};
}

void ProgressLine::update(double fraction, double elapsed_s, const std::string& detail) {
  const std::lock_guard lock(mMutex);
  if (elapsed_s - mLast < mEvery && fraction < 1.0) return;
  mLast = elapsed_s;
  const std::string left =
      fraction > 0.02 ? fmt::format("~{:.0f} s left", elapsed_s * (1.0 - fraction) / fraction) : "estimating time left";
  spdlog::info("{}: {:3.0f} %{}, {:.0f} s elapsed, {}", mWhat, 100.0 * fraction, detail.empty() ? "" : ", " + detail,
               elapsed_s, left);
}

nlohmann::json simulation_json(const db::SimulationRecord& r, bool reused) {
  nlohmann::json j{{"simulation_id", r.id},       {"reused", reused},          {"kind", std::string(db::to_string(r.kind))},
                   {"particles", r.particle_count}, {"wall_s", r.wall_s},      {"dt_s", r.dt_s},
                   {"threads", r.threads},        {"seed", r.seed},            {"code_version", r.code_version},
                   {"content_hash", r.content_hash}, {"output_dir", r.output_dir}, {"created_at", r.created_at}};
  if (r.experiment_id) j["experiment_id"] = *r.experiment_id;
  if (!r.series_name.empty()) j["series_name"] = r.series_name;
  nlohmann::json motion = nlohmann::json::array();
  for (const auto& m : r.motion)
    motion.push_back({{"axis", std::string(1, m.axis)}, {"amplitude_mm", m.amplitude_m * 1e3},
                      {"frequency_hz", m.frequency_hz}, {"phase_rad", m.phase_rad}});
  j["motion"] = motion;
  nlohmann::json res = nlohmann::json::object();
  // Result keys carry their unit in the name already (bed_height_m, youngs_modulus_pa, ...).
  for (const auto& v : r.results) res[v.key] = std::isfinite(v.value) ? nlohmann::json(v.value) : nlohmann::json(nullptr);
  j["results"] = res;
  if (!r.physics_json.empty()) {
    const auto p = nlohmann::json::parse(r.physics_json, nullptr, false);
    if (!p.is_discarded()) j["physics"] = p;
  }
  return j;
}

nlohmann::json prediction_json(const db::PredictionRecord& r, bool reused) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json values = nlohmann::json::array(), us = nlohmann::json::array(), ids = nlohmann::json::array();
  for (const auto& x : r.replica_rows) {
    values.push_back(num(x.value));
    us.push_back(num(x.u));
    ids.push_back(x.simulation_id ? nlohmann::json(*x.simulation_id) : nlohmann::json(nullptr));
  }
  nlohmann::json j{{"prediction_id", r.id},
                   {"reused", reused},
                   {"packing_density_bulk_eq8", num(r.value)},
                   {"packing_density_bulk_eq8_u", num(r.u)},
                   {"u_replicas", num(r.u_replicas)},
                   {"u_extrapolation", num(r.u_extrapolation)},
                   {"raw_packing_density_bulk_eq8", num(r.raw_value)},
                   {"correction", r.correction},
                   {"size_error", num(r.size_error)},
                   {"size_error_u", num(r.size_error_u)},
                   {"u_size", num(r.u_size)},
                   {"extrapolated_to_s", r.extrapolated_to_s},
                   {"law", r.law},
                   {"replicas", r.replicas},
                   {"converged", r.converged},
                   {"particles", r.particles},
                   {"replica_values", values},
                   {"replica_u", us},
                   {"replica_simulation_ids", ids},
                   {"code_version", r.code_version}};
  const auto detail = nlohmann::json::parse(r.detail_json, nullptr, false);
  if (!detail.is_discarded() && detail.contains("u_contains")) j["u_contains"] = detail["u_contains"];
  if (!detail.is_discarded() && detail.contains("container_correction")) {
    j["container_correction"] = detail["container_correction"];
    j["u_correction"] = detail.value("u_correction", nlohmann::json(nullptr));
    j["replica_container_corrections"] = detail.value("replica_corrections", nlohmann::json::array());
  }
  return j;
}

std::string simulation_text(const db::SimulationRecord& r, bool reused) {
  auto v = [&](const char* key) {
    const auto x = r.result(key);
    return x ? fmt::format("{:.4f}", *x) : std::string("n/a");
  };
  std::string s = fmt::format("simulation {} ({}{}): {} particles, dt {:g} s, {:.1f} s wall, output {}\n", r.id,
                              db::to_string(r.kind), reused ? ", reused" : "", r.particle_count, r.dt_s, r.wall_s,
                              r.output_dir);
  for (const auto& m : r.motion)
    s += fmt::format("  motion {}: A {:.4f} mm, f {:.3f} Hz, phi {:+.3f} rad\n", m.axis, m.amplitude_m * 1e3,
                     m.frequency_hz, m.phase_rad);
  if (const auto series = r.result("drive_series"); series && *series > 0.5) {
    const auto cut = r.result("drive_lowpass_harmonics");
    s += fmt::format("  drive: the measured displacement (series), low-pass {} f; the motion above is its fitted "
                     "fundamental\n",
                     cut ? fmt::format("{:g}", *cut) : std::string("?"));
  }
  s += fmt::format("  packing density A {}  B {}  C {}  bulk (Eq. 8) {}  peer region {}\n", v("packing_density_a"),
                   v("packing_density_b"), v("packing_density_c"), v("packing_density_bulk_eq8"),
                   v("packing_fraction_peer"));
  const auto cycles = r.result("vibrated_cycles");
  const auto conv = r.result("converged");
  if (cycles && conv) {
    s += fmt::format("  vibrated {:.1f} cycles, {}\n", *cycles,
                     *conv > 0.5 ? "settled by the stop rule" : "stopped at the cap (not settled)");
  }
  return s;
}

std::string parse_axes(const std::string& text) {
  std::string axes;
  for (const char c : text) {
    if (c != 'x' && c != 'y' && c != 'z') throw InputError("--axes", fmt::format("expected x, y, z letters, got '{}'", text));
    if (axes.find(c) == std::string::npos) axes += c;
  }
  if (axes.empty()) throw InputError("--axes", "give at least one axis");
  return axes;
}

std::pair<db::Powder, db::Container> find_powder_and_container(db::Connection& conn, const std::string& powder,
                                                               const std::string& container) {
  const auto p = db::find_powder(conn, powder);
  if (!p) throw InputError("--powder", fmt::format("powder '{}' not found (see `rigtwin powder list`)", powder));
  const auto c = db::find_container(conn, container);
  if (!c) throw InputError("--container", fmt::format("container '{}' not found (see `rigtwin container list`)", container));
  return {*p, *c};
}

void add_calibration_option(CLI::App* cmd, std::string& choice) {
  cmd->add_option("--calibration", choice, "contact parameters: active (the powder's active calibration, "
                                           "`rigtwin calibrate`; the material's own where it has none), none (the "
                                           "material's own) or a calibration id")
      ->capture_default_str();
}

std::string apply_calibration(db::Connection& conn, const db::Powder& powder, const std::string& choice,
                              twin::TwinOptions& o) {
  std::optional<db::CalibrationRecord> cal;
  if (choice == "none") return {};
  if (choice == "active") {
    cal = db::active_calibration(conn, powder.id);
    if (!cal) return {};
  } else {
    char* end = nullptr;
    const long long id = std::strtoll(choice.c_str(), &end, 10);
    if (choice.empty() || *end != '\0' || id <= 0) {
      throw InputError("--calibration", fmt::format("expected active, none or a calibration id, got '{}'", choice));
    }
    try {
      cal = db::get_calibration(conn, id);
    } catch (const InputError&) {
      throw InputError("--calibration", fmt::format("calibration {} not found (see `rigtwin calibrate list`)", id));
    }
    if (cal->powder_id != powder.id) {
      throw InputError("--calibration", fmt::format("calibration {} is of another powder (id {}), not '{}'", id,
                                                    cal->powder_id, powder.name));
    }
  }
  std::vector<std::string> parts;
  for (const db::CalibrationParameterRow& p : cal->parameters) {
    if (p.name == "friction") o.contact.friction = p.mean;
    else if (p.name == "rolling_friction") o.contact.rolling_friction = p.mean;
    else if (p.name == "surface_energy") o.contact.surface_energy_j_m2 = p.mean;
    else if (p.name == "restitution") o.contact.restitution = p.mean;
    parts.push_back(fmt::format("{} {:.4g}", p.name, p.mean));
  }
  o.calibration_id = cal->id;
  return fmt::format("calibration {} of powder '{}' ({}; posterior means)", cal->id, powder.name,
                     fmt::join(parts, ", "));
}

}  // namespace rigtwin::app
