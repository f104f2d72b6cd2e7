// The twin's scaled scene (see scene.hpp and docs/twin.md "Scaling rule").
#include "rigtwin/twin/scene.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/seed_mix.hpp"
#include "rigtwin/model/material.hpp"
#include "rigtwin/model/measuring_positions.hpp"
#include "rigtwin/model/number_text.hpp"
#include "rigtwin/model/psd.hpp"
#include "rigtwin/sim/catalogue_material.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::twin {
namespace {

constexpr const auto& cPositions_m = model::cPaperPositionHeights_m;  // A, B, C (Sec. 4.1)
/// Rayleigh fraction the softened modulus is fitted to (0.25 t_R of the smallest particle).
constexpr double cRayleighFraction = 0.25;
/// Gravity as the twin's scenes give it (sim's default uniform field).

/// The DEM material of the powder: the base scene's first, else the catalogue's entry for the
/// powder's material key (one record, sim/catalogue_material.hpp).
sim::MaterialProps catalogue_or_base_material(const db::Powder& p, const TwinOptions& o) {
  if (o.base) {
    if (o.base->materials.empty()) throw TwinError(Subject::base_scene, "the base scene has no [[materials]]");
    return o.base->materials.front();
  }
  try {
    return sim::catalogue_material(model::find_material(p.material_key));
  } catch (const InputError& e) {
    throw TwinError(Subject::powder, fmt::format("powder '{}' has material '{}', which the catalogue does not know "
                                                 "({}); give the DEM material with a base scene ([[materials]])",
                                                 p.name, p.material_key, e.what()));
  }
}

/// That material with TwinOptions::contact in place of its own contact parameters.
sim::MaterialProps material_for(const db::Powder& p, const TwinOptions& o) {
  sim::MaterialProps m = catalogue_or_base_material(p, o);
  const ContactParameters& c = o.contact;
  if (c.friction) m.friction = *c.friction;
  if (c.rolling_friction) m.rolling_friction = *c.rolling_friction;
  if (c.surface_energy_j_m2) m.surface_energy_j_m2 = *c.surface_energy_j_m2;
  if (c.restitution) m.restitution = *c.restitution;
  return m;
}

}  // namespace

std::uint64_t replica_seed(std::uint64_t seed, int replica) noexcept {
  if (replica <= 0) return seed;
  return mix_seed(seed, static_cast<std::uint64_t>(replica));
}

double stored_value(double v) {
  return model::parse_number(fmt::format("{:.12g}", v)).value_or(v);  // locale-independent
}

std::vector<double> stored_values(const std::vector<double>& v) {
  std::vector<double> out;
  out.reserve(v.size());
  for (const double x : v) out.push_back(stored_value(x));
  return out;
}

model::SizeDistribution powder_distribution(const db::Powder& p) {
  switch (p.psd_kind) {
    case db::PsdKind::mono: return model::SizeDistribution::mono(p.psd_diameter_m);
    case db::PsdKind::gaussian: return model::SizeDistribution::gaussian(p.psd_mean_m, p.psd_std_m);
    case db::PsdKind::lognormal: return model::SizeDistribution::lognormal(p.psd_geometric_mean_m, p.psd_geometric_std);
    case db::PsdKind::measured:
      if (p.psd_table_diameter_m.size() < 2) {
        throw TwinError(Subject::powder, fmt::format("powder '{}' has no particle size distribution (kind 'measured' without "
                                               "a table); add one: rigtwin powder add --name NEW --psd measured "
                                               "--table-um 10,20,30 --table-percent 0,50,100 (or --psd gaussian "
                                               "--mean-um M --std-um S) and log the experiment with it",
                                               p.name));
      }
      return model::SizeDistribution::measured(p.psd_table_diameter_m, p.psd_table_cumulative_percent);
  }
  throw TwinError(Subject::powder, "unknown PSD kind");
}

namespace {

/// The powder's distribution with its parameters as the scene stores them: powder_distribution
/// of the same record with its numbers passed through stored_value.
model::SizeDistribution stored_distribution(db::Powder p) {
  p.psd_diameter_m = stored_value(p.psd_diameter_m);
  p.psd_mean_m = stored_value(p.psd_mean_m);
  p.psd_std_m = stored_value(p.psd_std_m);
  p.psd_geometric_mean_m = stored_value(p.psd_geometric_mean_m);
  p.psd_geometric_std = stored_value(p.psd_geometric_std);
  p.psd_table_diameter_m = stored_values(p.psd_table_diameter_m);
  p.psd_table_cumulative_percent = stored_values(p.psd_table_cumulative_percent);
  return powder_distribution(p);
}

}  // namespace

double twin_time_step_s(const TwinOptions& o) noexcept {
  return o.base && o.base->time_step.fixed_s > 0.0 ? o.base->time_step.fixed_s : o.dt_s;
}

double twin_step_rule_speed_m_s(double fall_height_m) noexcept {
  // The scenes' own gravity: the fall is simulated.
  return std::max(std::sqrt(2.0 * sim::cDefaultGravity_m_s2 * std::max(fall_height_m, 0.0)), cStepRuleMinSpeed_m_s);
}

double twin_step_rule_s(double d_min_m, double fall_height_m) noexcept {
  return cStepTravel * 0.5 * d_min_m / twin_step_rule_speed_m_s(fall_height_m);
}

TwinBed plan_twin_bed(const db::Powder& p, const db::Container& c, double fill_height_m, double packing_before,
                      const TwinOptions& o) {
  TwinBed b;
  b.powder_name = p.name;
  b.container_name = c.name;
  b.material_key = p.material_key;
  b.particle_density_kg_m3 = p.particle_density_kg_m3;
  const model::SizeDistribution psd = powder_distribution(p);
  b.psd = stored_distribution(p);
  // Moments from a large seeded sample (the twin draws from the same distribution).
  const std::vector<double> d = psd.sample(20000, o.seed);
  double d1 = 0.0, d3 = 0.0;
  for (const double x : d) {
    d1 += x;
    d3 += x * x * x;
  }
  b.d_mean_m = d1 / static_cast<double>(d.size());
  const double mean_d3 = d3 / static_cast<double>(d.size());
  b.d_min_m = psd.min_m() > 0.0 ? psd.min_m() : *std::min_element(d.begin(), d.end());
  b.d_max_m = psd.max_m() > 0.0 && std::isfinite(psd.max_m()) ? psd.max_m() : *std::max_element(d.begin(), d.end());
  b.real_diameter_m = c.inner_diameter_m;
  b.real_fill_height_m = fill_height_m;
  b.packing_before = packing_before;

  // Paper Sec. 4.1: the inner diameter must hold >= 20 particle radii, else the wall decides
  // the packing. The real container must satisfy it before any scaling.
  const double d_limit = o.min_radii_across * 0.5 * b.d_mean_m;
  if (c.inner_diameter_m < d_limit) {
    throw TwinError(Subject::container, fmt::format("container '{}' (inner diameter {:.3f} mm) is narrower than {:g} mean "
                                              "particle radii of powder '{}' ({:.3f} mm): the bed cannot be "
                                              "represented; use a wider container or a finer powder",
                                              c.name, c.inner_diameter_m * 1e3, o.min_radii_across, p.name,
                                              d_limit * 1e3));
  }
  // Particles in the real bed: phi_before V_bed / <pi d^3 / 6>; the twin keeps phi and shape.
  const double v_particle = std::numbers::pi / 6.0 * mean_d3;
  const double n_real = packing_before * std::numbers::pi / 4.0 * c.inner_diameter_m * c.inner_diameter_m * fill_height_m / v_particle;
  double s = std::cbrt(static_cast<double>(o.target_particles) / n_real);
  const bool raised = s * c.inner_diameter_m < d_limit;
  if (raised) s = d_limit / c.inner_diameter_m;
  s = std::min(s, 1.0);
  b.scale = s;
  b.diameter_m = s * c.inner_diameter_m;
  b.fill_height_m = s * fill_height_m;
  b.particle_count = std::max<std::int64_t>(1, std::llround(n_real * s * s * s));
  if (raised) {
    // Said where it is made, not only in the stored notes: a user who asked for 200 particles and
    // runs 806 should know why the run takes four times longer.
    b.notes.push_back(fmt::format("{} particles asked, {} run: scale raised to keep the inner diameter at {:g} "
                                  "mean radii (paper Sec. 4.1), the twin's floor",
                                  o.target_particles, b.particle_count, o.min_radii_across));
    if (static_cast<double>(b.particle_count) > 1.1 * static_cast<double>(o.target_particles))
      spdlog::warn("twin: {}", b.notes.back());
  }
  if (b.particle_count > o.max_particles) {
    throw TwinError(Subject::bed_size, fmt::format("the scaled bed of powder '{}' in container '{}' needs {} particles "
                                                    "(> the limit {}): the bed is {:.1f} diameters tall",
                                                    p.name, c.name, b.particle_count, o.max_particles,
                                                    fill_height_m / c.inner_diameter_m));
  }
  // Random insertion at 20 % solids needs ~3x the bed height; the side wall must be taller.
  b.height_m = std::max(s * c.height_m, 4.0 * b.fill_height_m + 4.0 * b.d_max_m);
  for (const double h : cPositions_m) b.slab_heights_m.push_back(s * h);
  // Slabs of 3 d (the scene default) unless the scaled positions lie closer than that.
  b.slab_thickness_m = std::min(
      {3.0 * b.d_mean_m, 0.9 * s * (cPositions_m[1] - cPositions_m[0]), 2.0 * s * cPositions_m[0] - b.d_mean_m});
  b.slab_thickness_m = std::max(b.slab_thickness_m, b.d_mean_m);
  b.wall_margin_m = 2.0 * b.d_mean_m;
  if (b.diameter_m / 2.0 - b.wall_margin_m < 2.0 * b.d_mean_m) b.wall_margin_m = 0.5 * (b.diameter_m / 2.0 - b.d_mean_m);

  const sim::MaterialProps m = material_for(p, o);
  b.youngs_modulus_real_pa = m.youngs_modulus_pa;
  // The step asked for, else the step rule from the smallest particle and the fall from the top
  // of the insertion (the bed at 20 % solids); stored to 12 digits as the scene stores it.
  const double fall_m = b.fill_height_m * packing_before / cInsertionSolidFraction;
  const double asked_s = twin_time_step_s(o);
  b.dt_s = stored_value(asked_s > 0.0 ? asked_s : twin_step_rule_s(b.d_min_m, fall_m));
  if (!(asked_s > 0.0)) {
    b.notes.push_back(fmt::format("time step {:.3g} s by the step rule: the smallest particle ({:.1f} um) moves {:g} "
                                  "of its radius per step at {:.3g} m/s (the fall from the insertion's top, {:.3f} mm)",
                                  b.dt_s, b.d_min_m * 1e6, cStepTravel,
                                  twin_step_rule_speed_m_s(fall_m), fall_m * 1e3));
  }
  // The modulus whose Rayleigh time of the smallest particle is dt / 0.25.
  const double dt_s = b.dt_s;
  const double y_fit = sim::youngs_modulus_for_rayleigh_time(dt_s / cRayleighFraction, 0.5 * b.d_min_m,
                                                             p.particle_density_kg_m3, m.poisson_ratio);
  b.youngs_modulus_pa = std::min(m.youngs_modulus_pa, y_fit);
  // Surface energy scaled with the modulus so the JKR pull-off stays comparable:
  // gamma_twin = gamma (Y_twin / Y)^(2/5) (reference-physics.md "Adhesion").
  b.surface_energy_j_m2 = m.surface_energy_j_m2 * std::pow(b.youngs_modulus_pa / m.youngs_modulus_pa, 0.4);
  if (b.youngs_modulus_pa < m.youngs_modulus_pa) {
    b.notes.push_back(fmt::format("Young's modulus softened {:.3g} -> {:.3g} Pa so dt = {:g} s is 0.25 Rayleigh "
                                  "times of the smallest particle ({:.1f} um); surface energy {:.3g} -> {:.3g} J/m2",
                                  m.youngs_modulus_pa, b.youngs_modulus_pa, dt_s, b.d_min_m * 1e6,
                                  m.surface_energy_j_m2, b.surface_energy_j_m2));
  }
  if (!o.contact.empty()) {
    b.notes.push_back(fmt::format("contact parameters {}: sliding friction {:.4g}, rolling friction {:.4g}, surface "
                                  "energy {:.4g} J/m2, restitution {:.4g}",
                                  o.calibration_id > 0 ? fmt::format("from calibration {}", o.calibration_id)
                                                       : std::string("given"),
                                  m.friction, m.rolling_friction, m.surface_energy_j_m2, m.restitution));
  }
  b.material = m;
  b.material.name = m.name + "-twin";
  b.material.youngs_modulus_pa = b.youngs_modulus_pa;
  b.material.surface_energy_j_m2 = b.surface_energy_j_m2;
  b.material.density_kg_m3 = p.particle_density_kg_m3;
  b.notes.push_back(fmt::format("container {:.2f} mm x {:.2f} mm bed scaled by {:.4g} to {:.3f} mm x {:.3f} mm "
                                "({:.1f} mean radii across), {} particles; A/B/C at {:.3f}/{:.3f}/{:.3f} mm",
                                c.inner_diameter_m * 1e3, fill_height_m * 1e3, s, b.diameter_m * 1e3,
                                b.fill_height_m * 1e3, b.diameter_m / (0.5 * b.d_mean_m), b.particle_count,
                                b.slab_heights_m[0] * 1e3, b.slab_heights_m[1] * 1e3, b.slab_heights_m[2] * 1e3));
  return b;
}


double twin_envelope(double t, double length_s, double ramp_s) noexcept {
  const double edge = std::min(t, length_s - t);
  return edge < ramp_s ? 0.5 * (1.0 - std::cos(std::numbers::pi * edge / ramp_s)) : 1.0;
}

TwinMotionSamples twin_motion_samples(const TwinAxis& a, double length_s, double ramp_s) {
  // Eq. 15 under a C1 envelope e(t): (1 - cos(pi t / r)) / 2 over the first and the last ramp
  // period r, 1 between. The container starts and ends at its rest position with zero velocity,
  // so neither the start nor the return to rest (a wall jump of up to A otherwise) kicks the bed.
  // 64 samples per period: the piecewise-linear velocity stays within 0.2 % of Eq. 16's.
  if (!(a.frequency_hz > 0.0) || !std::isfinite(a.frequency_hz) || !(length_s > 0.0) || !std::isfinite(length_s)) {
    throw TwinError(Subject::vibration, fmt::format("axis {}: a sampled motion needs a frequency > 0 and a finite "
                                                    "length, got {} Hz over {} s",
                                                    a.axis, a.frequency_hz, length_s));
  }
  TwinMotionSamples m;
  const double step = 1.0 / (64.0 * a.frequency_hz);
  const auto n = static_cast<std::size_t>(std::ceil(length_s / step));
  for (std::size_t i = 0; i <= n; ++i) {
    double t = std::min(length_s, static_cast<double>(i) * step);
    // A sample a hair before the end is the end: kept apart, the two would be one time once the
    // scene stores them at 12 digits (stored_value), and the scene's series must increase.
    if (length_s - t < 1e-3 * step) t = length_s;
    const double env = twin_envelope(t, length_s, ramp_s);
    if (!m.times_s.empty() && !(t > m.times_s.back())) continue;  // times strictly increasing
    m.times_s.push_back(t);
    m.displacement_m.push_back(a.amplitude_m * env * std::sin(2.0 * std::numbers::pi * a.frequency_hz * t + a.phase_rad));
  }
  m.displacement_m.back() = 0.0;
  return m;
}

std::vector<std::string> twin_limitations(const TwinBed& b, Drive drive) {
  const char* rig = drive == Drive::series
                        ? "the container is rigid and moves as one body: table rocking, container compliance, air and "
                          "humidity are not modelled; the measured motion is replayed low-pass filtered (harmonics "
                          "above the cut-off and the sensor noise are left out)"
                        : "the container is rigid and moves as one body: table rocking, container compliance, air and "
                          "humidity are not modelled; harmonics of the measured motion are left out (pure sines, Eq. 15)";
  return {
      fmt::format("overburden: the bed is {:.3g} times shallower, so the pressure at A, B, C is that much lower "
                  "than in the real container",
                  1.0 / b.scale),
      fmt::format("walls: {:.0f} mean radii across instead of {:.0f}; wall ordering reaches further into the bed",
                  b.diameter_m / (0.5 * b.d_mean_m), b.real_diameter_m / (0.5 * b.d_mean_m)),
      "duration: a few vibration cycles instead of the experiment's full time (convergence is reported)",
      fmt::format("stiffness: Young's modulus {:.3g} Pa instead of {:.3g} Pa (larger overlaps, longer contacts)",
                  b.youngs_modulus_pa, b.youngs_modulus_real_pa),
      rig,
  };
}

}  // namespace rigtwin::twin
