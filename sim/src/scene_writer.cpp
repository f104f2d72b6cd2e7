// SceneSpec -> scene TOML, the canonical form of scene_writer.hpp (the inverse of scene.cpp).
#include "rigtwin/sim/scene_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <system_error>
#include <variant>

#include "rigtwin/model/error.hpp"
#include "toml_writer.hpp"

namespace rigtwin::sim {
namespace {

using detail::TomlWriter;

const std::string& material_name(const SceneSpec& inS, std::uint32_t inIndex, const std::string& inWhere) {
  if (inIndex >= inS.materials.size()) {
    throw InputError(inWhere, "material index " + std::to_string(inIndex) + " has no [[materials]] entry (the scene has " +
                                  std::to_string(inS.materials.size()) + ")");
  }
  return inS.materials[inIndex].name;
}

void write_material(TomlWriter& ioW, const MaterialProps& inM) {
  ioW.string("name", inM.name);
  ioW.number("youngs_modulus_pa", inM.youngs_modulus_pa);
  ioW.number("poisson_ratio", inM.poisson_ratio);
  ioW.number("density_kg_m3", inM.density_kg_m3);
  ioW.number("restitution", inM.restitution);
  ioW.number("friction", inM.friction);
  ioW.number("rolling_friction", inM.rolling_friction);
  ioW.number("surface_energy_j_m2", inM.surface_energy_j_m2);
  ioW.number("rolling_damping", inM.rolling_damping);
}

// The shortest decimal k (1 to 17 significant digits of inEstimate, then the doubles next to it)
// for which inMake(k) is the distribution inD, bit for bit; nullopt when none is.
template <class Make>
std::optional<double> cut_sigmas_for(const model::SizeDistribution& inD, double inEstimate, Make inMake) {
  auto gives = [&](double k) {
    if (!(k > 0.0) || !std::isfinite(k)) return false;
    try {
      return inMake(k) == inD;
    } catch (const InputError&) {
      return false;
    }
  };
  for (int digits = 1; digits <= 17; ++digits) {
    char buf[64];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, inEstimate, std::chars_format::general, digits);
    double k = 0.0;
    if (ec == std::errc{} && std::from_chars(buf, end, k).ec == std::errc{} && gives(k)) return k;
  }
  double up = inEstimate, down = inEstimate;
  for (int step = 0; step < 64; ++step) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, 0.0);
    if (gives(up)) return up;
    if (gives(down)) return down;
  }
  return std::nullopt;
}

void write_psd(TomlWriter& ioW, const model::SizeDistribution& inD) {
  using model::SizeDistribution;
  const std::string where = "particles.psd";
  auto cut = [&](double inEstimate, auto inMake) {
    const auto k = cut_sigmas_for(inD, inEstimate, inMake);
    if (!k) {
      throw InputError(where, "the truncation [" + detail::toml_number(inD.min_m()) + ", " + detail::toml_number(inD.max_m()) +
                                  "] m is not the one of any cut_sigmas; a scene cannot express it");
    }
    ioW.number("cut_sigmas", *k);
  };
  auto same_as = [&](const SizeDistribution& inMade) {
    if (!(inMade == inD)) {
      throw InputError(where, "the truncation [" + detail::toml_number(inD.min_m()) + ", " + detail::toml_number(inD.max_m()) +
                                  "] m is not the table's (or the diameter's); a scene cannot express it");
    }
  };
  ioW.string("kind", inD.name());
  if (const auto* m = std::get_if<model::MonoSize>(&inD.kind())) {
    ioW.number("diameter_m", m->diameter_m);
    same_as(SizeDistribution::mono(m->diameter_m));
  } else if (const auto* g = std::get_if<model::GaussianSize>(&inD.kind())) {
    ioW.number("mean_m", g->mean_m);
    ioW.number("std_m", g->std_m);
    cut((inD.max_m() - g->mean_m) / g->std_m,
        [&](double k) { return SizeDistribution::gaussian(g->mean_m, g->std_m, k); });
  } else if (const auto* l = std::get_if<model::LogNormalSize>(&inD.kind())) {
    ioW.number("geometric_mean_m", l->geometric_mean_m);
    ioW.number("geometric_std", l->geometric_std);
    cut(std::log(inD.max_m() / l->geometric_mean_m) / std::log(l->geometric_std),
        [&](double k) { return SizeDistribution::lognormal(l->geometric_mean_m, l->geometric_std, k); });
  } else if (const auto* t = std::get_if<model::MeasuredSize>(&inD.kind())) {
    ioW.numbers("diameter_m", t->diameter_m);
    ioW.numbers("cumulative_percent", t->cumulative_percent);
    same_as(SizeDistribution::measured(t->diameter_m, t->cumulative_percent));
  }
}

void write_axis(TomlWriter& ioW, const AxisMotion& inA) {
  if (const auto* s = std::get_if<SineMotion>(&inA)) {
    ioW.string("law", "sine");
    ioW.number("amplitude_m", s->amplitude_m);
    ioW.number("frequency_hz", s->frequency_hz);
    ioW.number("phase_rad", s->phase_rad);
    ioW.number("start_s", s->start_s);
    ioW.number("ramp_s", s->ramp_s);
  } else if (const auto* c = std::get_if<OneMinusCosMotion>(&inA)) {
    ioW.string("law", "one_minus_cos");
    ioW.number("amplitude_m", c->amplitude_m);
    ioW.number("frequency_hz", c->frequency_hz);
    ioW.number("start_s", c->start_s);
  } else if (const auto* m = std::get_if<SampledMotion>(&inA)) {
    ioW.string("law", "series");
    ioW.numbers("times_s", m->times_s);
    ioW.numbers("displacement_m", m->displacement_m);
  } else {
    ioW.string("law", "none");
  }
}

void write_stage(TomlWriter& ioW, const StageSpec& inS) {
  ioW.array_table("stages");
  ioW.string("kind", to_string(inS.kind));
  ioW.string("name", inS.name);
  if (inS.kind == StageSpec::Kind::vibrate) {
    // The parser sets max_time_s = cycles / f and then cycles = max_time_s * f (f the lowest
    // frequency): `cycles` is written only when that gives both back exactly.
    const double f = lowest_frequency_hz(inS.motion);
    const bool exact = inS.cycles != 0.0 && inS.cycles / f == inS.max_time_s && inS.max_time_s * f == inS.cycles;
    if (exact || (inS.max_time_s == 0.0 && inS.cycles != 0.0)) {
      ioW.number("cycles", inS.cycles);
    } else {
      ioW.number("max_time_s", inS.max_time_s);
    }
  } else {
    ioW.number("max_time_s", inS.max_time_s);
  }
  ioW.number("min_time_s", inS.min_time_s);
  ioW.number("check_interval_s", inS.check_interval_s);
  ioW.boolean("zero_velocities", inS.zero_velocities);
  ioW.string("checkpoint", inS.checkpoint);
  if (inS.kind == StageSpec::Kind::settle) ioW.number("kinetic_energy_below_j", inS.kinetic_energy_below_j);
  if (inS.kind != StageSpec::Kind::vibrate) return;
  ioW.number("density_tolerance", inS.density_tolerance);
  ioW.number("density_window_cycles", inS.density_window_cycles);
  if (inS.strobe_period_s > 0.0) {  // written only when used, so scenes without a strobe read as before
    ioW.number("strobe_period_s", inS.strobe_period_s);
    ioW.number("strobe_first_s", inS.strobe_first_s);
    ioW.number("settle_window_cycles", inS.settle_window_cycles);
    ioW.number("settle_tolerance", inS.settle_tolerance);
  }
  static constexpr const char* cAxis[3] = {"x", "y", "z"};
  for (std::size_t k = 0; k < 3; ++k) {
    ioW.table(std::string("stages.motion.") + cAxis[k]);
    write_axis(ioW, inS.motion.axes[k]);
  }
}

// Relative to inBase when inBase / relative is the same path again, else as held.
std::string scene_path(const std::filesystem::path& inP, const std::filesystem::path& inBase) {
  const std::filesystem::path rel = inP.lexically_relative(inBase);
  if (!rel.empty() && inBase / rel == inP) return rel.generic_string();
  return inP.generic_string();
}

void write_insertion(TomlWriter& ioW, const SceneSpec& inS, const std::filesystem::path& inBase) {
  const InsertionSpec& in = inS.insertion;
  ioW.table("insertion");
  ioW.string("method", to_string(in.method));
  switch (in.method) {
    case InsertionSpec::Method::random:
      if (in.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        throw InputError("insertion.seed", "a TOML integer holds at most 2^63 - 1, got " + std::to_string(in.seed));
      }
      ioW.integer("seed", static_cast<std::int64_t>(in.seed));
      ioW.number("clearance_m", in.clearance_m);
      if (in.region_radius_m != 0.0) ioW.number("region_radius_m", in.region_radius_m);
      ioW.number("region_z_min_m", in.region_z_min_m);
      if (in.region_z_max_m != 0.0) ioW.number("region_z_max_m", in.region_z_max_m);
      ioW.number("solid_fraction", in.solid_fraction);
      ioW.integer("max_attempts", in.max_attempts);
      return;
    case InsertionSpec::Method::explicit_list:
      for (std::size_t k = 0; k < in.particles.size(); ++k) {
        const ExplicitParticle& p = in.particles[k];
        ioW.array_table("insertion.particles");
        if (p.id != -1) ioW.integer("id", p.id);
        ioW.string("material", material_name(inS, p.material, "insertion.particles[" + std::to_string(k) + "].material"));
        ioW.number("diameter_m", p.diameter_m);
        if (p.density_kg_m3 != 0.0) ioW.number("density_kg_m3", p.density_kg_m3);
        ioW.vec3("position_m", p.position_m);
        ioW.vec3("velocity_m_s", p.velocity_m_s);
        ioW.vec3("angular_velocity_rad_s", p.angular_velocity_rad_s);
      }
      return;
    case InsertionSpec::Method::data_file:
    case InsertionSpec::Method::checkpoint:
      ioW.string("path", scene_path(in.path, inBase));
      if (in.method == InsertionSpec::Method::data_file) {
        std::vector<std::string> names;
        for (const std::uint32_t m : in.type_materials) names.push_back(material_name(inS, m, "insertion.type_materials"));
        ioW.strings("type_materials", names);
      }
      ioW.boolean("zero_velocities", in.zero_velocities);
      return;
  }
}

void write_particles(TomlWriter& ioW, const SceneSpec& inS) {
  const ParticlesSpec& p = inS.particles;
  ioW.table("particles");
  ioW.string("material", material_name(inS, p.material, "particles.material"));
  if (p.count != 0) ioW.integer("count", p.count);
  if (p.fill_mass_kg != 0.0) ioW.number("fill_mass_kg", p.fill_mass_kg);
  if (p.density_kg_m3 != 0.0) ioW.number("density_kg_m3", p.density_kg_m3);
  if (p.psd) {
    ioW.table("particles.psd");
    write_psd(ioW, *p.psd);
  }
}

void write_physics(TomlWriter& ioW, const SceneSpec& inS) {
  for (const MaterialProps& m : inS.materials) {
    ioW.array_table("materials");
    write_material(ioW, m);
  }
  ioW.table("wall_material");
  write_material(ioW, inS.wall_material);

  ioW.table("mixing");
  ioW.string("restitution", to_string(inS.mixing.restitution));
  ioW.string("friction", to_string(inS.mixing.friction));
  ioW.string("rolling_friction", to_string(inS.mixing.rolling_friction));
  ioW.string("surface_energy", to_string(inS.mixing.surface_energy));
  ioW.string("rolling_damping", to_string(inS.mixing.rolling_damping));

  const ContactModelChoice& c = inS.contact;
  ioW.table("contact");
  ioW.string("normal", to_string(c.normal));
  ioW.string("tangential", to_string(c.tangential));
  ioW.string("rolling", to_string(c.rolling));
  ioW.string("adhesion", to_string(c.adhesion));
  ioW.number("reference_speed_m_s", c.reference_speed_m_s);
  if (c.linear_stiffness_n_m != 0.0) ioW.number("linear_stiffness_n_m", c.linear_stiffness_n_m);
  ioW.boolean("clamp_normal_force", c.clamp_normal_force);
  ioW.number("vdw_min_separation_m", c.vdw_min_separation_m);
  ioW.number("vdw_cutoff_m", c.vdw_cutoff_m);
  ioW.number("auto_bond_threshold", c.auto_bond_threshold);

  ioW.table("time_step");
  if (inS.time_step.fixed_s != 0.0) {
    ioW.number("fixed_s", inS.time_step.fixed_s);
  } else {
    ioW.number("rayleigh_fraction", inS.time_step.rayleigh_fraction);
    ioW.number("hertz_steps", inS.time_step.hertz_steps);
    ioW.number("hertz_speed_m_s", inS.time_step.hertz_speed_m_s);
  }

  ioW.table("engine");
  ioW.number("skin_m", inS.skin_m);
  ioW.vec3("gravity_m_s2", inS.gravity_m_s2);
  ioW.integer("threads", inS.threads);
  ioW.integer("reorder_every_steps", inS.reorder_every_steps);
  ioW.number("max_overlap_ratio", inS.stability.max_overlap_ratio);
  ioW.integer("check_every_steps", inS.stability.check_every_steps);
  ioW.number("energy_factor", inS.stability.energy_factor);
}

void write_results(TomlWriter& ioW, const SceneSpec& inS) {
  const MeasureSpec& m = inS.measure;
  ioW.table("measure");
  ioW.numbers("slab_heights_m", m.slab_heights_m);
  ioW.number("slab_thickness_m", m.slab_thickness_m);
  ioW.number("wall_margin_m", m.wall_margin_m);
  ioW.boolean("peer_region", m.peer_region);
  ioW.number("peer_diameter_m", m.peer_diameter_m);
  ioW.boolean("bulk_eq8", m.bulk_eq8);
  ioW.number("probe_radius_m", m.probe_radius_m);
  ioW.number("contact_gap_m", m.contact_gap_m);

  const OutputSpec& o = inS.output;
  ioW.table("output");
  ioW.boolean("series_csv", o.series_csv);
  ioW.number("series_interval_s", o.series_interval_s);
  ioW.boolean("dump", o.dump);
  ioW.number("dump_interval_s", o.dump_interval_s);
  ioW.boolean("vtk", o.vtk);
  ioW.number("vtk_interval_s", o.vtk_interval_s);
  ioW.string("vtk_format", o.vtk_format == VtkFormat::legacy ? "legacy" : "xml");
  ioW.boolean("final_state_csv", o.final_state_csv);
}

}  // namespace

std::string write_scene(const SceneSpec& inScene, const std::filesystem::path& inBaseDir) {
  TomlWriter w;
  w.comment("rigtwin scene, canonical form (sim::write_scene; every key in docs/scenes.md)");
  w.table("scene");
  w.string("name", inScene.name);
  w.string("description", inScene.description);
  write_physics(w, inScene);

  const ContainerSpec& c = inScene.container;
  w.table("container");
  w.number("diameter_m", c.diameter_m);
  w.number("height_m", c.height_m);
  w.number("floor_z_m", c.floor_z_m);
  w.boolean("lid", c.lid);
  w.strings("moving_walls", c.moving_walls);

  write_particles(w, inScene);
  write_insertion(w, inScene, inBaseDir);
  for (const StageSpec& s : inScene.stages) write_stage(w, s);
  write_results(w, inScene);
  return w.text();
}

}  // namespace rigtwin::sim
