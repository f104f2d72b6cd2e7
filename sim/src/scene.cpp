// Scene file parser: TOML -> SceneSpec, strict (see scene.hpp and docs/scenes.md).
#include "rigtwin/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/material.hpp"
#include "rigtwin/sim/catalogue_material.hpp"
#include "text_io.hpp"
#include "toml_reader.hpp"

namespace rigtwin::sim {
namespace {

std::string stage_number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

using detail::TomlReader;

MaterialProps read_material(TomlReader& t, bool need_name) {
  MaterialProps m;
  if (auto cat = t.string("catalogue")) {
    try {
      m = catalogue_material(model::find_material(*cat));
    } catch (const InputError& e) {
      t.fail("catalogue", e.what());
    }
  }
  if (auto v = t.string("name")) m.name = *v;
  if (need_name && m.name.empty()) t.fail_self("expected 'name' (or 'catalogue') for the material");
  if (auto v = t.positive("youngs_modulus_pa", "Pa")) m.youngs_modulus_pa = *v;
  if (auto v = t.in_range("poisson_ratio", 0.0, 0.4999, "dimensionless")) m.poisson_ratio = *v;
  if (auto v = t.positive("density_kg_m3", "kg/m^3")) m.density_kg_m3 = *v;
  if (auto v = t.in_range("restitution", 1e-6, 1.0, "coefficient of restitution e")) m.restitution = *v;
  if (auto v = t.positive("friction", "sliding mu", true)) m.friction = *v;
  if (auto v = t.positive("rolling_friction", "mu_r", true)) m.rolling_friction = *v;
  if (auto v = t.positive("surface_energy_j_m2", "J/m^2, gamma; w = 2 gamma", true)) m.surface_energy_j_m2 = *v;
  if (auto v = t.positive("rolling_damping", "EPSD damping ratio", true)) m.rolling_damping = *v;
  if (!(m.youngs_modulus_pa > 0.0)) t.fail_self("expected youngs_modulus_pa > 0 (or a catalogue material)");
  if (!(m.density_kg_m3 > 0.0)) t.fail_self("expected density_kg_m3 > 0 (or a catalogue material)");
  t.finish();
  return m;
}

std::uint32_t material_index(const SceneSpec& s, TomlReader& t, std::string_view key, const std::string& name) {
  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    if (s.materials[k].name == name) return static_cast<std::uint32_t>(k);
  }
  std::string known;
  for (const auto& m : s.materials) known += (known.empty() ? "" : ", ") + m.name;
  t.fail(key, "unknown material '" + name + "', expected one of the [[materials]] names: " + known);
}

model::SizeDistribution read_psd(TomlReader& t) {
  const auto kind = t.string("kind");
  if (!kind) t.fail_self("expected kind = \"mono\", \"gaussian\", \"lognormal\" or \"measured\"");
  auto need = [&](std::string_view key, std::string_view expect) {
    auto v = t.positive(key, expect);
    if (!v) t.fail_self("expected " + std::string(key) + " (" + std::string(expect) + ") for kind '" + *kind + "'");
    return *v;
  };
  // model/psd validates the parameters; its InputError is re-thrown naming this table.
  auto build = [&](auto&& make) -> model::SizeDistribution {
    t.finish("for kind '" + *kind + "'");
    try {
      return make();
    } catch (const InputError& e) {
      t.fail_self(e.what());
    }
  };
  if (*kind == "mono") {
    const double d = need("diameter_m", "m");
    return build([&] { return model::SizeDistribution::mono(d); });
  }
  if (*kind == "gaussian") {
    const double mean = need("mean_m", "m");
    const double sd = need("std_m", "m");
    const double cut = t.positive("cut_sigmas", "truncation, standard deviations").value_or(3.0);
    return build([&] { return model::SizeDistribution::gaussian(mean, sd, cut); });
  }
  if (*kind == "lognormal") {
    const double dg = need("geometric_mean_m", "m");
    const double sg = need("geometric_std", "sigma_g > 1");
    const double cut = t.positive("cut_sigmas", "truncation, geometric standard deviations").value_or(3.0);
    return build([&] { return model::SizeDistribution::lognormal(dg, sg, cut); });
  }
  if (*kind == "measured") {
    auto d = t.numbers("diameter_m", "m, increasing");
    auto c = t.numbers("cumulative_percent", "% passing, 0 ... 100");
    if (!d || !c) t.fail_self("expected diameter_m and cumulative_percent arrays for kind 'measured'");
    return build([&] { return model::SizeDistribution::measured(*d, *c); });
  }
  t.fail("kind", "unknown PSD kind '" + *kind + "', expected mono, gaussian, lognormal or measured");
}

// A displacement series from a CSV file with a header row (comma separated).
SampledMotion read_motion_csv(TomlReader& t, const std::filesystem::path& file, const std::string& tcol,
                              const std::string& dcol) {
  const std::string text = detail::slurp(file);
  SampledMotion m;
  std::size_t line_no = 0, it = std::string::npos, id = std::string::npos, ncols = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t e = text.find('\n', pos);
    std::string ln = text.substr(pos, e == std::string::npos ? std::string::npos : e - pos);
    pos = e == std::string::npos ? text.size() : e + 1;
    ++line_no;
    if (!ln.empty() && ln.back() == '\r') ln.pop_back();
    if (ln.empty() || ln[0] == '#') continue;
    std::vector<std::string> cells;
    std::size_t a = 0;
    for (;;) {
      const std::size_t b = ln.find(',', a);
      std::string c = ln.substr(a, b == std::string::npos ? std::string::npos : b - a);
      c.erase(0, c.find_first_not_of(" \t"));
      c.erase(c.find_last_not_of(" \t") + 1);
      cells.push_back(c);
      if (b == std::string::npos) break;
      a = b + 1;
    }
    const std::string where = file.string() + ":" + std::to_string(line_no);
    if (it == std::string::npos) {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (cells[k] == tcol) it = k;
        if (cells[k] == dcol) id = k;
      }
      if (it == std::string::npos || id == std::string::npos) {
        throw InputError(where, "header must name the columns '" + tcol + "' and '" + dcol + "'");
      }
      ncols = cells.size();
      continue;
    }
    if (cells.size() != ncols) throw InputError(where, "expected " + std::to_string(ncols) + " columns");
    double tv = 0.0, dv = 0.0;
    if (!detail::to_double(cells[it], tv) || !detail::to_double(cells[id], dv)) {
      throw InputError(where, "expected numbers in columns '" + tcol + "' and '" + dcol + "'");
    }
    if (!m.times_s.empty() && !(tv > m.times_s.back())) throw InputError(where, "times must increase strictly");
    m.times_s.push_back(tv);
    m.displacement_m.push_back(dv);
  }
  if (m.times_s.size() < 2) t.fail("file", "the series needs at least 2 samples, got " + std::to_string(m.times_s.size()));
  return m;
}

AxisMotion read_axis(TomlReader& t, const std::filesystem::path& base) {
  const auto law = t.string("law").value_or("sine");
  if (law == "none") {
    t.finish("for law 'none'");
    return NoMotion{};
  }
  if (law == "sine" || law == "one_minus_cos") {
    const auto a = t.positive("amplitude_m", "m", true);
    const auto f = t.positive("frequency_hz", "Hz");
    if (!a || !f) t.fail_self("expected amplitude_m and frequency_hz for law '" + law + "'");
    const double start = t.positive("start_s", "s, after the stage start", true).value_or(0.0);
    if (law == "one_minus_cos") {
      t.finish("for law 'one_minus_cos'");
      return OneMinusCosMotion{*a, *f, start};
    }
    SineMotion s{*a, *f, 0.0, start, 0.0};
    const auto prad = t.number("phase_rad", "rad");
    const auto pdeg = t.number("phase_deg", "degrees");
    if (prad && pdeg) t.fail("phase_deg", "give phase_rad or phase_deg, not both");
    s.phase_rad = prad ? *prad : pdeg ? *pdeg * std::numbers::pi / 180.0 : 0.0;
    s.ramp_s = t.positive("ramp_s", "s", true).value_or(0.0);
    t.finish("for law 'sine'");
    return s;
  }
  if (law == "series") {
    SampledMotion m;
    auto times = t.numbers("times_s", "s");
    auto disp = t.numbers("displacement_m", "m");
    auto file = t.string("file");
    const std::string tcol = t.string("time_column").value_or("t_s");
    const std::string dcol = t.string("displacement_column").value_or("displacement_m");
    if (file && (times || disp)) t.fail("file", "give a file or inline times_s/displacement_m, not both");
    if (file) {
      m = read_motion_csv(t, base / *file, tcol, dcol);
    } else {
      if (!times || !disp || times->size() != disp->size() || times->size() < 2) {
        t.fail_self("expected times_s and displacement_m of equal length >= 2 (or file = \"motion.csv\")");
      }
      for (std::size_t k = 1; k < times->size(); ++k) {
        if (!((*times)[k] > (*times)[k - 1])) t.fail("times_s", "times must increase strictly (element " + std::to_string(k) + ")");
      }
      m.times_s = *times;
      m.displacement_m = *disp;
    }
    t.finish("for law 'series'");
    return m;
  }
  t.fail("law", "unknown motion law '" + law + "', expected sine, one_minus_cos, series or none");
}

StageSpec read_stage(TomlReader& t, const std::filesystem::path& base) {
  StageSpec s;
  const auto kind = t.string("kind");
  if (!kind) t.fail_self("expected kind = \"settle\", \"vibrate\" or \"rest\"");
  if (*kind == "settle") s.kind = StageSpec::Kind::settle;
  else if (*kind == "vibrate") s.kind = StageSpec::Kind::vibrate;
  else if (*kind == "rest") s.kind = StageSpec::Kind::rest;
  else t.fail("kind", "unknown stage kind '" + *kind + "', expected settle, vibrate or rest");
  s.name = t.string("name").value_or(*kind);
  s.max_time_s = t.positive("max_time_s", "s").value_or(0.0);
  s.min_time_s = t.positive("min_time_s", "s", true).value_or(0.0);
  s.check_interval_s = t.positive("check_interval_s", "s").value_or(1e-3);
  s.zero_velocities = t.boolean("zero_velocities").value_or(false);
  s.checkpoint = t.string("checkpoint").value_or("");
  if (s.kind == StageSpec::Kind::settle) {
    s.kinetic_energy_below_j = t.positive("kinetic_energy_below_j", "J", true).value_or(0.0);
    if (!(s.max_time_s > 0.0)) t.fail_self("a settle stage needs max_time_s > 0 (the limit if the energy never falls)");
  } else if (s.kind == StageSpec::Kind::rest) {
    if (!(s.max_time_s > 0.0)) t.fail_self("a rest stage needs max_time_s > 0 (its duration)");
  } else {
    auto motion = t.table("motion");
    if (!motion) t.fail_self("a vibrate stage needs a [stages.motion] table with x, y and/or z");
    const char* axes[] = {"x", "y", "z"};
    for (std::size_t k = 0; k < 3; ++k) {
      if (auto ax = motion->table(axes[k])) s.motion.axes[k] = read_axis(*ax, base);
    }
    motion->finish("(expected x, y, z)");
    try {
      s.motion.validate(motion->path().c_str());
    } catch (const InputError& e) {
      motion->fail_self(e.what());
    }
    if (!s.motion.moves()) motion->fail_self("no axis moves: give at least one of x, y, z with a law");
    s.cycles = t.positive("cycles", "periods of the lowest frequency").value_or(0.0);
    s.density_tolerance = t.positive("density_tolerance", "change of packing fraction", true).value_or(0.0);
    s.density_window_cycles = t.positive("density_window_cycles", "periods").value_or(3.0);
    const double fmin = lowest_frequency_hz(s.motion);
    if (s.cycles > 0.0) {
      if (!std::isfinite(fmin)) t.fail("cycles", "cycles needs a periodic axis (sine or one_minus_cos); use max_time_s");
      if (s.max_time_s > 0.0) t.fail("cycles", "give cycles or max_time_s, not both");
      s.max_time_s = s.cycles / fmin;
    }
    if (!(s.max_time_s > 0.0)) t.fail_self("a vibrate stage needs cycles > 0 or max_time_s > 0");
    if (s.density_tolerance > 0.0 && !std::isfinite(fmin)) {
      t.fail("density_tolerance", "needs a periodic axis to define the window in cycles");
    }
    s.strobe_period_s = t.positive("strobe_period_s", "s (one cycle of the motion)", true).value_or(0.0);
    s.strobe_first_s = t.positive("strobe_first_s", "s after the stage start", true).value_or(0.0);
    s.settle_window_cycles = t.positive("settle_window_cycles", "strobe samples", true).value_or(0.0);
    s.settle_tolerance = t.positive("settle_tolerance", "drift between two windows in units of the readings' scatter", true)
                             .value_or(0.0);
    if (s.settle_window_cycles > 0.0 && !(s.strobe_period_s > 0.0)) {
      t.fail("settle_window_cycles", "needs strobe_period_s > 0: the stop rule reads the strobe series");
    }
    if (s.settle_window_cycles > 0.0 && (s.settle_window_cycles < 2.0 || s.settle_window_cycles != std::floor(s.settle_window_cycles))) {
      t.fail("settle_window_cycles", "a whole number of strobe readings >= 2 (two windows of it are compared)");
    }
    if (s.settle_window_cycles > 0.0 && !(s.settle_tolerance > 0.0)) {
      t.fail("settle_tolerance", "needs a tolerance > 0 when settle_window_cycles is given");
    }
    if (s.settle_window_cycles > 0.0 && s.strobe_first_s + 2.0 * s.settle_window_cycles * s.strobe_period_s > s.max_time_s) {
      t.fail("settle_window_cycles", "the stop rule compares two windows of " + stage_number_text(s.settle_window_cycles) +
                                         " strobe readings, which take longer than the stage (max_time_s " +
                                         stage_number_text(s.max_time_s) + " s): lengthen the stage or shorten the window");
    }
    if (std::isfinite(fmin)) s.cycles = s.max_time_s * fmin;
  }
  if (s.min_time_s > s.max_time_s) t.fail("min_time_s", "must not exceed max_time_s");
  t.finish("for a " + *kind + " stage");
  return s;
}

void read_insertion(SceneSpec& s, TomlReader& t, const std::filesystem::path& base) {
  InsertionSpec& in = s.insertion;
  const std::string method = t.string("method").value_or("random");
  if (method == "random") {
    in.method = InsertionSpec::Method::random;
    if (auto v = t.integer("seed", 0, "random seed")) in.seed = static_cast<std::uint64_t>(*v);
    in.clearance_m = t.positive("clearance_m", "m", true).value_or(0.0);
    in.region_radius_m = t.positive("region_radius_m", "m").value_or(0.0);
    in.region_z_min_m = t.positive("region_z_min_m", "m above the floor", true).value_or(0.0);
    in.region_z_max_m = t.positive("region_z_max_m", "m above the floor").value_or(0.0);
    if (auto v = t.in_range("solid_fraction", 1e-3, 0.5, "fill fraction of the insertion region")) in.solid_fraction = *v;
    if (auto v = t.integer("max_attempts", 1, "tries per particle")) in.max_attempts = *v;
    if (in.region_z_max_m > 0.0 && !(in.region_z_max_m > in.region_z_min_m)) t.fail("region_z_max_m", "must exceed region_z_min_m");
  } else if (method == "explicit") {
    in.method = InsertionSpec::Method::explicit_list;
    auto list = t.tables("particles");
    if (list.empty()) t.fail_self("method 'explicit' needs [[insertion.particles]] entries");
    for (auto& p : list) {
      ExplicitParticle e;
      if (auto id = p.integer("id", 1, "persistent id")) e.id = *id;
      if (auto m = p.string("material")) e.material = material_index(s, p, "material", *m);
      const auto d = p.positive("diameter_m", "m");
      if (!d) p.fail_self("expected diameter_m > 0");
      e.diameter_m = *d;
      e.density_kg_m3 = p.positive("density_kg_m3", "kg/m^3").value_or(0.0);
      const auto x = p.vec3("position_m", "m");
      if (!x) p.fail_self("expected position_m = [x, y, z]");
      e.position_m = *x;
      e.velocity_m_s = p.vec3("velocity_m_s", "m/s").value_or(Vec3{});
      e.angular_velocity_rad_s = p.vec3("angular_velocity_rad_s", "rad/s").value_or(Vec3{});
      p.finish();
      in.particles.push_back(e);
    }
  } else if (method == "data_file" || method == "checkpoint") {
    in.method = method == "data_file" ? InsertionSpec::Method::data_file : InsertionSpec::Method::checkpoint;
    const auto path = t.string("path");
    if (!path || path->empty()) t.fail_self("method '" + method + "' needs path = \"...\" (relative to the scene file)");
    in.path = base / *path;
    if (!std::filesystem::is_regular_file(in.path)) t.fail("path", "no such file: " + in.path.string());
    if (method == "data_file") {
      if (auto names = t.strings("type_materials")) {
        for (const auto& n : *names) in.type_materials.push_back(material_index(s, t, "type_materials", n));
      }
    }
    in.zero_velocities = t.boolean("zero_velocities").value_or(false);
  } else {
    t.fail("method", "unknown insertion method '" + method + "', expected random, explicit, data_file or checkpoint");
  }
  t.finish("for insertion method '" + method + "'");
}

}  // namespace

std::string_view to_string(StageSpec::Kind k) noexcept {
  switch (k) {
    case StageSpec::Kind::settle: return "settle";
    case StageSpec::Kind::vibrate: return "vibrate";
    case StageSpec::Kind::rest: return "rest";
  }
  return "?";
}

std::string_view to_string(InsertionSpec::Method m) noexcept {
  switch (m) {
    case InsertionSpec::Method::random: return "random";
    case InsertionSpec::Method::explicit_list: return "explicit";
    case InsertionSpec::Method::data_file: return "data_file";
    case InsertionSpec::Method::checkpoint: return "checkpoint";
  }
  return "?";
}

SceneSpec parse_scene(std::string_view toml_text, const std::string& file_name, const std::filesystem::path& base_dir) {
  toml::table root;
  try {
    root = toml::parse(toml_text, file_name);
  } catch (const toml::parse_error& e) {
    throw InputError(file_name + ":" + std::to_string(e.source().begin.line), std::string(e.description()));
  }
  SceneSpec s;
  s.file = file_name;
  TomlReader top(root, "", file_name);

  if (auto t = top.table("scene")) {
    s.name = t->string("name").value_or("");
    s.description = t->string("description").value_or("");
    t->finish();
  }
  auto mats = top.tables("materials");
  if (mats.empty()) top.fail_self("expected at least one [[materials]] entry");
  for (auto& m : mats) {
    s.materials.push_back(read_material(m, true));
    for (std::size_t k = 0; k + 1 < s.materials.size(); ++k) {
      if (s.materials[k].name == s.materials.back().name) m.fail("name", "duplicate material name '" + s.materials.back().name + "'");
    }
  }
  s.wall_material = s.materials.front();
  if (auto w = top.table("wall_material")) {
    const bool has_cat = w->has("catalogue");
    MaterialProps base = s.wall_material;
    // Without a catalogue entry the wall starts from the first particle material and overrides.
    if (!has_cat && !w->has("youngs_modulus_pa")) {
      MaterialProps m = base;
      if (auto v = w->string("name")) m.name = *v;
      if (auto v = w->positive("youngs_modulus_pa", "Pa")) m.youngs_modulus_pa = *v;
      if (auto v = w->in_range("poisson_ratio", 0.0, 0.4999, "dimensionless")) m.poisson_ratio = *v;
      if (auto v = w->positive("density_kg_m3", "kg/m^3")) m.density_kg_m3 = *v;
      if (auto v = w->in_range("restitution", 1e-6, 1.0, "coefficient of restitution e")) m.restitution = *v;
      if (auto v = w->positive("friction", "sliding mu", true)) m.friction = *v;
      if (auto v = w->positive("rolling_friction", "mu_r", true)) m.rolling_friction = *v;
      if (auto v = w->positive("surface_energy_j_m2", "J/m^2", true)) m.surface_energy_j_m2 = *v;
      if (auto v = w->positive("rolling_damping", "EPSD damping ratio", true)) m.rolling_damping = *v;
      w->finish();
      s.wall_material = m;
    } else {
      s.wall_material = read_material(*w, false);
    }
    if (s.wall_material.name.empty()) s.wall_material.name = "wall";
  }
  if (auto t = top.table("mixing")) {
    auto rule = [&](std::string_view key, MixingRule& out) {
      if (auto v = t->string(key)) out = parse_mixing_rule(*v, t->where(key));
    };
    rule("restitution", s.mixing.restitution);
    rule("friction", s.mixing.friction);
    rule("rolling_friction", s.mixing.rolling_friction);
    rule("surface_energy", s.mixing.surface_energy);
    rule("rolling_damping", s.mixing.rolling_damping);
    t->finish();
  }
  if (auto t = top.table("contact")) {
    if (auto v = t->string("normal")) s.contact.normal = parse_normal_model(*v, t->where("normal"));
    if (auto v = t->string("tangential")) s.contact.tangential = parse_tangential_model(*v, t->where("tangential"));
    if (auto v = t->string("rolling")) s.contact.rolling = parse_rolling_model(*v, t->where("rolling"));
    if (auto v = t->string("adhesion")) s.contact.adhesion = parse_adhesion_model(*v, t->where("adhesion"));
    if (auto v = t->positive("reference_speed_m_s", "m/s")) s.contact.reference_speed_m_s = *v;
    if (auto v = t->positive("linear_stiffness_n_m", "N/m")) s.contact.linear_stiffness_n_m = *v;
    if (auto v = t->boolean("clamp_normal_force")) s.contact.clamp_normal_force = *v;
    if (auto v = t->positive("vdw_min_separation_m", "m")) s.contact.vdw_min_separation_m = *v;
    if (auto v = t->positive("vdw_cutoff_m", "m")) s.contact.vdw_cutoff_m = *v;
    if (auto v = t->positive("auto_bond_threshold", "Bond number", true)) s.contact.auto_bond_threshold = *v;
    if (s.contact.normal == NormalModel::linear_spring_dashpot && !(s.contact.linear_stiffness_n_m > 0.0)) {
      t->fail_self("normal = \"linear_spring_dashpot\" needs linear_stiffness_n_m > 0");
    }
    t->finish();
  }
  if (auto t = top.table("time_step")) {
    const auto fixed = t->positive("fixed_s", "s");
    const auto frac = t->in_range("rayleigh_fraction", 1e-3, 1.0, "fraction of the Rayleigh time");
    const auto hs = t->positive("hertz_steps", "steps per Hertz contact time");
    const auto hv = t->positive("hertz_speed_m_s", "impact speed for the Hertz time, m/s");
    if (fixed && (frac || hs || hv)) t->fail("fixed_s", "give fixed_s, or the automatic keys (rayleigh_fraction, hertz_steps, hertz_speed_m_s), not both");
    s.time_step.fixed_s = fixed.value_or(0.0);
    if (frac) s.time_step.rayleigh_fraction = *frac;
    if (hs) s.time_step.hertz_steps = *hs;
    if (hv) s.time_step.hertz_speed_m_s = *hv;
    t->finish();
  }
  if (auto t = top.table("engine")) {
    s.skin_m = t->positive("skin_m", "m; 0: 0.2 d_min", true).value_or(0.0);
    if (auto v = t->vec3("gravity_m_s2", "m/s^2")) s.gravity_m_s2 = *v;
    if (auto v = t->integer("threads", 1, "OpenMP threads")) s.threads = static_cast<int>(*v);
    if (auto v = t->integer("reorder_every_steps", 1, "steps")) s.reorder_every_steps = static_cast<int>(*v);
    if (auto v = t->positive("max_overlap_ratio", "overlap / radius")) s.stability.max_overlap_ratio = *v;
    if (auto v = t->integer("check_every_steps", 1, "steps")) s.stability.check_every_steps = static_cast<int>(*v);
    if (auto v = t->positive("energy_factor", "x energy budget")) s.stability.energy_factor = *v;
    t->finish();
  }
  if (auto t = top.table("container")) {
    const auto d = t->positive("diameter_m", "m, inner diameter");
    const auto h = t->positive("height_m", "m");
    if (!d || !h) t->fail_self("expected diameter_m and height_m");
    s.container.diameter_m = *d;
    s.container.height_m = *h;
    s.container.floor_z_m = t->number_or("floor_z_m", 0.0, "m");
    s.container.lid = t->boolean("lid").value_or(false);
    if (auto w = t->strings("moving_walls")) {
      for (const auto& n : *w) {
        if (n != "side" && n != "floor" && n != "lid") t->fail("moving_walls", "unknown wall '" + n + "', expected side, floor or lid");
      }
      s.container.moving_walls = *w;
    }
    t->finish();
  } else {
    top.fail_self("expected a [container] table (diameter_m, height_m)");
  }
  const std::filesystem::path& base = base_dir;
  if (auto t = top.table("insertion")) {
    read_insertion(s, *t, base);
  } else {
    top.fail_self("expected an [insertion] table (method = random, explicit, data_file or checkpoint)");
  }
  if (auto t = top.table("particles")) {
    if (auto m = t->string("material")) s.particles.material = material_index(s, *t, "material", *m);
    if (auto p = t->table("psd")) s.particles.psd = read_psd(*p);
    if (auto c = t->integer("count", 1, "particles")) s.particles.count = *c;
    s.particles.fill_mass_kg = t->positive("fill_mass_kg", "kg").value_or(0.0);
    s.particles.density_kg_m3 = t->positive("density_kg_m3", "kg/m^3").value_or(0.0);
    if (s.particles.count > 0 && s.particles.fill_mass_kg > 0.0) t->fail("fill_mass_kg", "give count or fill_mass_kg, not both");
    t->finish();
  }
  if (s.insertion.method == InsertionSpec::Method::random) {
    if (!s.particles.psd) top.fail_self("random insertion needs [particles] with a psd table");
    if (s.particles.count <= 0 && !(s.particles.fill_mass_kg > 0.0)) {
      top.fail_self("random insertion needs [particles] count or fill_mass_kg");
    }
  }
  for (auto& st : top.tables("stages")) s.stages.push_back(read_stage(st, base));
  if (s.stages.empty()) top.fail_self("expected at least one [[stages]] entry (settle, vibrate or rest)");
  if (auto t = top.table("measure")) {
    if (auto v = t->numbers("slab_heights_m", "m above the floor")) s.measure.slab_heights_m = *v;
    s.measure.slab_thickness_m = t->positive("slab_thickness_m", "m", true).value_or(0.0);
    s.measure.wall_margin_m = t->positive("wall_margin_m", "m", true).value_or(0.0);
    s.measure.peer_region = t->boolean("peer_region").value_or(true);
    s.measure.peer_diameter_m = t->positive("peer_diameter_m", "m", true).value_or(0.0);
    s.measure.bulk_eq8 = t->boolean("bulk_eq8").value_or(true);
    s.measure.probe_radius_m = t->positive("probe_radius_m", "m", true).value_or(0.0);
    s.measure.contact_gap_m = t->positive("contact_gap_m", "m", true).value_or(0.0);
    t->finish();
  }
  if (auto t = top.table("output")) {
    s.output.series_interval_s = t->positive("series_interval_s", "s", true).value_or(0.0);
    s.output.dump_interval_s = t->positive("dump_interval_s", "s", true).value_or(0.0);
    s.output.vtk_interval_s = t->positive("vtk_interval_s", "s", true).value_or(0.0);
    s.output.series_csv = t->boolean("series_csv").value_or(true);
    s.output.dump = t->boolean("dump").value_or(true);
    s.output.vtk = t->boolean("vtk").value_or(true);
    if (const auto f = t->string("vtk_format")) {
      if (*f == "xml") s.output.vtk_format = VtkFormat::xml;
      else if (*f == "legacy") s.output.vtk_format = VtkFormat::legacy;
      else t->fail("vtk_format", "expected \"xml\" (.vtp + .pvd) or \"legacy\" (.vtk), got \"" + *f + "\"");
    }
    s.output.final_state_csv = t->boolean("final_state_csv").value_or(false);
    t->finish();
  }
  top.finish();
  return s;
}

SceneSpec load_scene(const std::filesystem::path& path) {
  const std::string text = detail::slurp(path);
  const std::filesystem::path base = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  return parse_scene(text, path.string(), base);
}

}  // namespace rigtwin::sim
