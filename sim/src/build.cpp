// SceneSpec -> engine configuration and particles (see build.hpp). The stage runner is in
// stage_runner.cpp.
#include "rigtwin/sim/build.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <unordered_map>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/data_file.hpp"

namespace rigtwin::sim {
namespace {

constexpr double cPi = std::numbers::pi;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

double particle_density(const SceneSpec& s, std::uint32_t material, double given) {
  return given > 0.0 ? given : s.materials.at(material).density_kg_m3;
}

// Random sequential addition in a vertical cylinder, after peers/gen_init.py: a hash grid of
// cell size d_max; candidates are drawn until one overlaps nothing.
void insert_random(const SceneSpec& s, BuiltScene& b) {
  const ParticlesSpec& ps = s.particles;
  const InsertionSpec& in = s.insertion;
  const model::SizeDistribution& psd = *ps.psd;
  const double rho = particle_density(s, ps.material, ps.density_kg_m3);
  std::vector<double> diam;
  if (ps.count > 0) {
    diam = psd.sample(static_cast<std::size_t>(ps.count), in.seed);
  } else {
    // Fill mass: draw a generous batch with the seed and keep the prefix that reaches the mass.
    const model::SizeStats st = psd.stats();
    const double m_mean = rho * cPi / 6.0 * (st.mean_m * st.mean_m * st.mean_m + 3.0 * st.mean_m * st.std_m * st.std_m);
    const auto guess = static_cast<std::size_t>(1.5 * ps.fill_mass_kg / m_mean) + 16;
    if (guess > 50'000'000) throw InputError("particles.fill_mass_kg", "needs more than 5e7 particles");
    const auto all = psd.sample(guess, in.seed);
    double m = 0.0;
    for (const double d : all) {
      if (m >= ps.fill_mass_kg) break;
      diam.push_back(d);
      m += rho * cPi / 6.0 * d * d * d;
    }
    if (m < ps.fill_mass_kg) throw InputError("particles.fill_mass_kg", "sample too small; report this");
  }
  const std::size_t n = diam.size();
  const double dmax = *std::max_element(diam.begin(), diam.end());
  const double dmean = std::accumulate(diam.begin(), diam.end(), 0.0) / static_cast<double>(n);
  b.mean_diameter_m = dmean;
  const double rc = 0.5 * s.container.diameter_m;
  const double clearance = in.clearance_m > 0.0 ? in.clearance_m : 0.05 * dmean;
  const double region_r = in.region_radius_m > 0.0 ? std::min(in.region_radius_m, rc) : rc;
  double vsolid = 0.0;
  for (const double d : diam) vsolid += cPi / 6.0 * d * d * d;
  const double floor = s.container.floor_z_m;
  const double z0 = floor + in.region_z_min_m;
  double ztop = in.region_z_max_m > 0.0 ? floor + in.region_z_max_m
                                        : z0 + vsolid / (in.solid_fraction * cPi * (region_r - clearance) * (region_r - clearance));
  if (!(in.region_z_max_m > 0.0)) {
    // A few spheres in a wide container: the solid-fraction height can be under one diameter;
    // the region is then one layer high (the fraction is lower than asked, which is harmless).
    const double one_layer = 1.5 * dmax + 2.0 * clearance;
    if (ztop - z0 < one_layer) {
      ztop = z0 + one_layer;
      b.notes.push_back("insertion region raised to one layer (" + fmt(one_layer) + " m): the solid_fraction height was less");
    }
  }
  if (s.container.lid) ztop = std::min(ztop, floor + s.container.height_m);
  if (!(ztop - z0 > dmax + 2.0 * clearance) || !(region_r - 0.5 * dmax - clearance > 0.0)) {
    throw InputError("insertion", "the insertion region (radius " + fmt(region_r) + " m, height " +
                                      fmt(ztop - z0) + " m) is smaller than the largest particle (d = " +
                                      fmt(dmax) + " m) with its clearance");
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return diam[a] > diam[c]; });
  std::mt19937_64 rng(in.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cell = dmax;
  auto key = [&](double x, double y, double z) {
    const auto cx = static_cast<std::int64_t>(std::floor(x / cell)) + (1 << 20);
    const auto cy = static_cast<std::int64_t>(std::floor(y / cell)) + (1 << 20);
    const auto cz = static_cast<std::int64_t>(std::floor((z - floor) / cell)) + (1 << 20);
    return (static_cast<std::uint64_t>(cx) << 42) | (static_cast<std::uint64_t>(cy) << 21) | static_cast<std::uint64_t>(cz);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  std::vector<Vec3> pos(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    const double ri = 0.5 * diam[i];
    const double rlim = region_r - ri - clearance;
    const double zlo = z0 + ri + clearance;
    const double zhi = std::max(zlo, ztop - ri);
    bool placed = false;
    for (std::int64_t t = 0; t < in.max_attempts && !placed; ++t) {
      double x = 0.0, y = 0.0;
      do {
        x = rlim * (2.0 * unit(rng) - 1.0);
        y = rlim * (2.0 * unit(rng) - 1.0);
      } while (x * x + y * y > rlim * rlim);
      const double z = zlo + (zhi - zlo) * unit(rng);
      bool ok = true;
      for (int dx = -1; dx <= 1 && ok; ++dx)
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dz = -1; dz <= 1 && ok; ++dz) {
            const auto it = grid.find(key(x + dx * cell, y + dy * cell, z + dz * cell));
            if (it == grid.end()) continue;
            for (const std::size_t j : it->second) {
              const double rr = ri + 0.5 * diam[j];
              const Vec3 d = pos[j] - Vec3{x, y, z};
              if (norm2(d) < rr * rr) {
                ok = false;
                break;
              }
            }
          }
      if (ok) {
        pos[i] = {x, y, z};
        grid[key(x, y, z)].push_back(i);
        placed = true;
      }
    }
    if (!placed) {
      throw InputError("insertion", "could not place particle " + std::to_string(k + 1) + " of " + std::to_string(n) +
                                        " after " + std::to_string(in.max_attempts) +
                                        " tries; lower insertion.solid_fraction or raise region_z_max_m");
    }
  }
  b.particles.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    b.particles.add(ParticleInit{static_cast<std::int64_t>(i + 1), ps.material, 0.5 * diam[i], rho, pos[i], {}, {}});
  }
  b.notes.push_back("random insertion: " + std::to_string(n) + " particles, d_mean " + fmt(dmean) + " m, d_max " +
                    fmt(dmax) + " m, region r <= " + fmt(region_r - clearance) + " m, z " + fmt(z0) + " .. " +
                    fmt(ztop) + " m, seed " + std::to_string(in.seed));
}

void insert_data_file(const SceneSpec& s, BuiltScene& b) {
  const DataFile d = read_data_file(s.insertion.path);
  b.particles.reserve(d.size());
  double dsum = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::uint32_t mat = 0;
    if (!s.insertion.type_materials.empty()) {
      if (d.type[i] > s.insertion.type_materials.size()) {
        throw InputError(s.insertion.path.string(), "atom type " + std::to_string(d.type[i]) +
                                                        " has no entry in insertion.type_materials");
      }
      mat = s.insertion.type_materials[d.type[i] - 1];
    }
    b.particles.add(ParticleInit{d.id[i], mat, 0.5 * d.diameter_m[i], d.density_kg_m3[i], {d.x_m[i], d.y_m[i], d.z_m[i]},
                                 {d.vx_m_s[i], d.vy_m_s[i], d.vz_m_s[i]},
                                 {d.wx_rad_s[i], d.wy_rad_s[i], d.wz_rad_s[i]}});
    dsum += d.diameter_m[i];
  }
  b.mean_diameter_m = d.size() ? dsum / static_cast<double>(d.size()) : 0.0;
  b.notes.push_back("data file " + s.insertion.path.string() + ": " + std::to_string(d.size()) + " particles" +
                    (d.has_velocities ? " with velocities" : " at rest"));
}

}  // namespace

EngineConfig engine_config(const SceneSpec& s) {
  EngineConfig c;
  c.materials = s.materials;
  c.wall_materials = {s.wall_material};
  c.mixing = s.mixing;
  c.model = s.contact;
  c.gravity_m_s2 = s.gravity_m_s2;
  c.dt = s.time_step;
  c.skin_m = s.skin_m;
  c.threads = s.threads;
  c.reorder_every_steps = s.reorder_every_steps;
  c.stability = s.stability;
  const double floor = s.container.floor_z_m;
  add_cylinder_container(c, 0.5 * s.container.diameter_m, floor,
                         s.container.lid ? std::optional<double>(floor + s.container.height_m) : std::nullopt, 0);
  for (WallSpec& w : c.walls) {
    w.moves = std::find(s.container.moving_walls.begin(), s.container.moving_walls.end(), w.name) !=
              s.container.moving_walls.end();
  }
  return c;
}

BuiltScene build_scene(const SceneSpec& s) {
  BuiltScene b;
  b.config = engine_config(s);
  switch (s.insertion.method) {
    case InsertionSpec::Method::random: insert_random(s, b); break;
    case InsertionSpec::Method::data_file: insert_data_file(s, b); break;
    case InsertionSpec::Method::explicit_list: {
      double dsum = 0.0;
      std::int64_t next = 1;
      for (const ExplicitParticle& e : s.insertion.particles) {
        const std::int64_t id = e.id > 0 ? e.id : next;
        next = std::max(next, id) + 1;
        b.particles.add(ParticleInit{id, e.material, 0.5 * e.diameter_m, particle_density(s, e.material, e.density_kg_m3),
                                     e.position_m, e.velocity_m_s, e.angular_velocity_rad_s});
        dsum += e.diameter_m;
      }
      b.mean_diameter_m = dsum / static_cast<double>(s.insertion.particles.size());
      b.notes.push_back("explicit list: " + std::to_string(s.insertion.particles.size()) + " particles");
      break;
    }
    case InsertionSpec::Method::checkpoint: {
      b.restart = read_checkpoint(s.insertion.path);
      const ParticleStore& p = b.restart->particles;
      b.particles = copy_particles_exact(p.ids(), p.types(), p.radii(), p.masses(), p.positions(), p.velocities(),
                                         p.angular_velocities(), p.forces(), p.torques());
      double dsum = 0.0;
      for (const double r : p.radii()) dsum += 2.0 * r;
      b.mean_diameter_m = p.size() ? dsum / static_cast<double>(p.size()) : 0.0;
      b.notes.push_back("checkpoint " + s.insertion.path.string() + ": " + std::to_string(p.size()) + " particles at t = " +
                        fmt(b.restart->time_s) + " s (stage '" + b.restart->stage_name + "')" +
                        (s.insertion.zero_velocities ? ", positions only" : ", continuing"));
      break;
    }
  }
  for (std::size_t i = 0; i < b.particles.size(); ++i) {
    if (b.particles.types()[i] >= s.materials.size()) {
      throw InputError("particle " + std::to_string(b.particles.ids()[i]), "type has no [[materials]] entry");
    }
  }
  return b;
}

SphereArrays sphere_arrays(const ParticleStore& p) {
  SphereArrays a;
  const std::size_t n = p.size();
  a.x.resize(n);
  a.y.resize(n);
  a.z.resize(n);
  a.r.assign(p.radii().begin(), p.radii().end());
  for (std::size_t i = 0; i < n; ++i) {
    a.x[i] = p.positions()[i].x;
    a.y[i] = p.positions()[i].y;
    a.z[i] = p.positions()[i].z;
  }
  return a;
}

}  // namespace rigtwin::sim
