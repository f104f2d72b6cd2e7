// The twin's scenes as typed sim::SceneSpec (see scene.hpp; docs/twin.md "Scaling rule"). The
// twin never spells a scene key: it fills the spec, sim::write_scene writes the stored text, and
// that text is what runs (parse_scene(write_scene(s)) == s, tests/twin/scene_spec_test.cpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rigtwin/sim/scene_writer.hpp"
#include "rigtwin/twin/drive.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {
namespace {

/// What both scenes share: name, the twin's material (walls of the same), the contact model and
/// time step (the base scene's when given), the scaled container, the A/B/C measurement and the
/// outputs.
sim::SceneSpec common_scene(const TwinBed& b, const TwinOptions& o, const std::string& name) {
  sim::SceneSpec s;
  s.name = name;
  sim::MaterialProps m = b.material;
  m.youngs_modulus_pa = stored_value(m.youngs_modulus_pa);
  m.poisson_ratio = stored_value(m.poisson_ratio);
  m.density_kg_m3 = stored_value(m.density_kg_m3);
  m.restitution = stored_value(m.restitution);
  m.friction = stored_value(m.friction);
  m.rolling_friction = stored_value(m.rolling_friction);
  m.surface_energy_j_m2 = stored_value(m.surface_energy_j_m2);
  m.rolling_damping = stored_value(m.rolling_damping);
  s.materials = {m};
  s.wall_material = m;  // the container is of the powder's material (as the peers' walls)
  if (o.base) {
    s.contact = o.base->contact;
  } else {
    s.contact.adhesion = sim::AdhesionModel::automatic;  // adhesion where the Bond number calls for it
  }
  s.time_step.fixed_s = stored_value(b.dt_s);
  s.container.diameter_m = stored_value(b.diameter_m);
  s.container.height_m = stored_value(b.height_m);
  s.measure.slab_heights_m = stored_values(b.slab_heights_m);
  s.measure.slab_thickness_m = stored_value(b.slab_thickness_m);
  s.measure.wall_margin_m = stored_value(b.wall_margin_m);
  s.measure.peer_region = true;
  s.measure.bulk_eq8 = true;
  s.measure.probe_radius_m = stored_value(b.d_mean_m);
  s.output.dump = false;
  s.output.vtk = true;
  return s;
}

/// The measured trace the series drive replays on axis a.
const MeasuredTrace& trace_of(const TwinAxis& a, const std::vector<MeasuredTrace>& traces) {
  for (const MeasuredTrace& t : traces) {
    if (t.axis == a.axis) return t;
  }
  std::string have;
  for (const MeasuredTrace& t : traces) have += (have.empty() ? "" : ", ") + t.channel;
  throw TwinError(Subject::drive, fmt::format("the series drive replays the measured displacement of every moving "
                                              "axis, but axis {} ({:.4g} mm at {:.4g} Hz) has no measured channel "
                                              "(channels given: {}); drive it with the fitted sine",
                                              a.axis, a.amplitude_m * 1e3, a.frequency_hz,
                                              have.empty() ? "none" : have));
}

}  // namespace

sim::SceneSpec settle_scene(const TwinBed& b, const TwinOptions& o) {
  sim::SceneSpec s = common_scene(b, o, "settle " + b.powder_name + " in " + b.container_name + " (scaled)");
  s.file = "settle.toml";
  s.particles.material = 0;
  s.particles.psd = b.psd;
  s.particles.count = b.particle_count;
  s.insertion.method = sim::InsertionSpec::Method::random;
  s.insertion.seed = replica_seed(o.seed, o.replica);
  s.insertion.solid_fraction = cInsertionSolidFraction;
  // Settled when the kinetic energy per particle is below 1e-6 of m g d of a mean particle.
  const double m_mean = b.particle_density_kg_m3 * std::numbers::pi / 6.0 * std::pow(b.d_mean_m, 3);
  const double ke_stop = 1e-6 * static_cast<double>(b.particle_count) * m_mean * sim::cDefaultGravity_m_s2 * b.d_mean_m;
  sim::StageSpec settle;
  settle.kind = sim::StageSpec::Kind::settle;
  settle.name = "settle";
  settle.max_time_s = stored_value(o.settle_s);
  settle.min_time_s = stored_value(0.3 * o.settle_s);
  settle.kinetic_energy_below_j = stored_value(ke_stop);
  settle.check_interval_s = stored_value(o.settle_s / 30.0);
  settle.checkpoint = "settled.ckpt";
  s.stages = {settle};
  return s;
}

double vibration_length_s(const TwinOptions& o, double lowest_frequency_hz) noexcept {
  const double period = 1.0 / lowest_frequency_hz;
  return std::max(std::min(period * (o.cycles + 2.0), o.max_vibration_s), 2.0 * period);
}

sim::SceneSpec vibrate_scene(const TwinBed& b, const TwinOptions& o, const std::filesystem::path& base_dir,
                             const std::string& checkpoint_path, const std::vector<TwinAxis>& axes,
                             const std::vector<MeasuredTrace>& traces) {
  if (axes.empty()) throw TwinError(Subject::vibration, "no axis moves");
  double f_min = axes.front().frequency_hz;
  for (const TwinAxis& a : axes) f_min = std::min(f_min, a.frequency_hz);
  if (!(f_min > 0.0) || !std::isfinite(f_min)) {
    throw TwinError(Subject::vibration, fmt::format("every moving axis needs a frequency > 0, got {} Hz", f_min));
  }
  const double period = 1.0 / f_min;
  // `cycles` periods plus one period of ramp in and one of ramp out, capped at max_vibration_s
  // (never below the two ramps).
  const double length_s = vibration_length_s(o, f_min);
  std::string what = "vibrate " + b.powder_name + " in " + b.container_name + ":";
  for (const TwinAxis& a : axes) what += fmt::format(" {} {:.4g} mm {:.4g} Hz", a.axis, a.amplitude_m * 1e3, a.frequency_hz);
  if (o.drive == Drive::series) what += fmt::format(" (measured series, low-pass {:g} f)", o.lowpass_harmonics);
  sim::SceneSpec s = common_scene(b, o, what);
  s.file = "twin.toml";
  s.insertion.method = sim::InsertionSpec::Method::checkpoint;
  s.insertion.path = base_dir / checkpoint_path;
  s.insertion.zero_velocities = true;
  sim::StageSpec vib;
  vib.kind = sim::StageSpec::Kind::vibrate;
  vib.name = "vibrate";
  vib.max_time_s = stored_value(length_s);
  vib.check_interval_s = stored_value(period / 4.0);
  for (const TwinAxis& a : axes) {
    const std::size_t k = static_cast<std::size_t>(a.axis - 'x');
    if (a.axis < 'x' || a.axis > 'z') throw TwinError(Subject::vibration, fmt::format("unknown axis '{}'", a.axis));
    const TwinMotionSamples m = o.drive == Drive::series
                                    ? series_motion_samples(trace_of(a, traces), a, length_s, period, o.lowpass_harmonics)
                                    : twin_motion_samples(a, length_s, period);
    vib.motion.axes[k] = sim::SampledMotion{stored_values(m.times_s), stored_values(m.displacement_m)};
  }
  const StrobePlan strobe = strobe_plan(axes);
  vib.strobe_period_s = stored_value(strobe.period_s);
  vib.strobe_first_s = stored_value(strobe.first_s);
  if (o.settle_window_cycles > 0.0) {
    const double needed_s = strobe.first_s + 2.0 * o.settle_window_cycles * strobe.period_s;
    if (needed_s > length_s) {
      throw TwinError(Subject::stop_rule,
                      fmt::format("the stop rule compares two windows of {:g} cycles ({:.4g} s with the ramp in), "
                                  "but the vibration is capped at {:.4g} s ({:g} cycles at {:.4g} Hz, at most {:.4g} s)",
                                  o.settle_window_cycles, needed_s, length_s, o.cycles, f_min, o.max_vibration_s));
    }
    vib.settle_window_cycles = o.settle_window_cycles;
    vib.settle_tolerance = stored_value(o.settle_tolerance);
    // The rule may not end the vibration before the compaction fits have their readings (a
    // 4-parameter law with the scatter estimated needs 7: model/compaction_law.hpp; one spare).
    const double min_s = strobe.first_s + (cMinStrobeReadings - 1.5) * strobe.period_s;  // half a period before the 8th
    if (min_s > length_s) {
      throw TwinError(Subject::stop_rule,
                      fmt::format("a prediction needs {} strobe readings ({:.4g} s with the ramp in), but the "
                                  "vibration is capped at {:.4g} s ({:g} cycles, at most {:.4g} s)",
                                  cMinStrobeReadings, min_s, length_s, o.cycles, o.max_vibration_s));
    }
    vib.min_time_s = stored_value(min_s);
  }
  sim::StageSpec rest;
  rest.kind = sim::StageSpec::Kind::rest;
  rest.name = "rest";
  rest.max_time_s = stored_value(o.rest_s);
  rest.check_interval_s = stored_value(o.rest_s / 2.0);
  s.stages = {vib, rest};
  return s;
}

StrobePlan strobe_plan(const std::vector<TwinAxis>& axes) {
  if (axes.empty()) throw TwinError(Subject::vibration, "no axis moves");
  const TwinAxis* ref = &axes.front();
  double f_min = axes.front().frequency_hz;
  for (const TwinAxis& a : axes) {
    f_min = std::min(f_min, a.frequency_hz);
    if (ref->axis != 'z' && (a.axis == 'z' || a.frequency_hz < ref->frequency_hz)) ref = &a;
  }
  StrobePlan p;
  p.axis = ref->axis;
  p.period_s = 1.0 / ref->frequency_hz;
  const double ramp_s = 1.0 / f_min;
  // Upward zero crossings of sin(2 pi f t + phi): f t = n - phi / (2 pi). The first at or after the ramp.
  const double cycles_at_ramp = ref->frequency_hz * ramp_s + ref->phase_rad / (2.0 * std::numbers::pi);
  p.first_s = (std::ceil(cycles_at_ramp - 1e-9) - ref->phase_rad / (2.0 * std::numbers::pi)) * p.period_s;
  return p;
}

std::string scene_text(const sim::SceneSpec& scene, const std::filesystem::path& base_dir) {
  return "# rigtwin twin scene (docs/twin.md); written by sim::write_scene\n" + sim::write_scene(scene, base_dir);
}

}  // namespace rigtwin::twin
