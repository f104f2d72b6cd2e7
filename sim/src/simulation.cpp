// The DEM engine (simulation.hpp): velocity Verlet (Eq. 9-10, LAMMPS fix nve/sphere half steps),
// Verlet-list rebuilds with skin, spatial re-sorting, walls that follow the container motion,
// and the instability checks.
#include "rigtwin/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include <spdlog/spdlog.h>

#include "kernel.hpp"
#include "pair_table.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/restitution.hpp"
#include "rigtwin/sim/timestep.hpp"

namespace rigtwin::sim {

namespace {

std::string fmt_g(double inV) {
  std::ostringstream s;
  s.precision(4);
  s << inV;
  return s.str();
}

constexpr std::size_t cKeChunk = 4096;  // fixed chunks: sums independent of thread count

}  // namespace

struct Simulation::Impl {
  EngineConfig cfg;
  ParticleStore p;
  double dt = 0.0;
  double time = 0.0;
  std::int64_t step = 0;
  double time0 = 0.0;        // t = time0 + (step - step0) dt: no accumulated round-off
  std::int64_t step0 = 0;
  std::string dt_reason;
  double dt_stable_estimate = 0.0;
  std::vector<PhysicsTerm> terms;
  std::unique_ptr<detail::KernelBase> kernel;
  std::vector<detail::WallRuntime> walls;
  std::vector<Vec3> ref_pos;
  Vec3 wall_disp_at_build{};
  /// Every wall moves with the container (or there is none): the lists are then checked in the
  /// container's frame (step()), where a bed vibrated as a whole hardly moves.
  bool walls_move_together = true;
  double skin = 0.0;
  detail::ForceStats stats;
  double peak_overlap = 0.0;  ///< max of stats.max_overlap_ratio over every evaluation
  std::int64_t rebuilds = 0;
  double energy_budget = 0.0;
  AdhesionModel adhesion = AdhesionModel::none;

  void validate();
  void choose_adhesion();
  void choose_dt();
  void make_kernel();
  void update_walls(double inT);
  void rebuild();
  void reorder();
  void compute_forces();
  [[nodiscard]] KineticEnergy kinetic() const;
  void check_energy() const;
  [[noreturn]] void fail(const std::string& inWhat) const {
    const double suggest = std::min(dt_stable_estimate, 0.5 * dt);
    throw InstabilityError(inWhat + " at step " + std::to_string(step) + " (t = " + fmt_g(time) + " s, dt = " +
                               fmt_g(dt) + " s); suggested time step: " + fmt_g(suggest) + " s or smaller",
                           step, suggest);
  }
};

void Simulation::Impl::validate() {
  if (cfg.materials.empty()) throw InputError("materials", "at least one particle material is needed");
  auto check_mat = [](const MaterialProps& m, const std::string& where) {
    if (!(m.youngs_modulus_pa > 0.0)) throw InputError(where + ".youngs_modulus_pa", "must be > 0, got " + fmt_g(m.youngs_modulus_pa));
    if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5)) throw InputError(where + ".poisson_ratio", "must be in (-1, 0.5), got " + fmt_g(m.poisson_ratio));
    if (!(m.restitution > 0.0 && m.restitution <= 1.0)) throw InputError(where + ".restitution", "must be in (0, 1], got " + fmt_g(m.restitution));
    if (!(m.friction >= 0.0)) throw InputError(where + ".friction", "must be >= 0, got " + fmt_g(m.friction));
    if (!(m.rolling_friction >= 0.0)) throw InputError(where + ".rolling_friction", "must be >= 0, got " + fmt_g(m.rolling_friction));
    if (!(m.surface_energy_j_m2 >= 0.0)) throw InputError(where + ".surface_energy_j_m2", "must be >= 0, got " + fmt_g(m.surface_energy_j_m2));
  };
  for (std::size_t k = 0; k < cfg.materials.size(); ++k) check_mat(cfg.materials[k], "materials[" + std::to_string(k) + "]");
  if (cfg.wall_materials.empty()) cfg.wall_materials = {cfg.materials.front()};
  for (std::size_t k = 0; k < cfg.wall_materials.size(); ++k) check_mat(cfg.wall_materials[k], "wall_materials[" + std::to_string(k) + "]");
  for (std::size_t k = 0; k < cfg.walls.size(); ++k) {
    const auto& w = cfg.walls[k];
    const std::string where = "walls[" + std::to_string(k) + "]";
    if (w.material >= cfg.wall_materials.size()) throw InputError(where + ".material", "no wall material " + std::to_string(w.material));
    if (w.kind == WallSpec::Kind::cylinder_inner && !(w.radius_m > 0.0)) throw InputError(where + ".radius_m", "must be > 0, got " + fmt_g(w.radius_m));
    if (w.kind == WallSpec::Kind::plane && std::abs(norm(w.normal) - 1.0) > 1e-9) throw InputError(where + ".normal", "must be a unit vector");
  }
  if (cfg.model.normal == NormalModel::linear_spring_dashpot && !(cfg.model.linear_stiffness_n_m > 0.0)) {
    throw InputError("model.linear_stiffness_n_m", "linear_spring_dashpot needs k_n > 0 N/m, got " + fmt_g(cfg.model.linear_stiffness_n_m));
  }
  if (cfg.model.normal == NormalModel::hertz_brilliantov && !(cfg.model.reference_speed_m_s > 0.0)) {
    throw InputError("model.reference_speed_m_s", "must be > 0, got " + fmt_g(cfg.model.reference_speed_m_s));
  }
  if (!(cfg.dt.fixed_s >= 0.0)) throw InputError("dt.fixed_s", "must be >= 0 (0 = automatic), got " + fmt_g(cfg.dt.fixed_s));
  if (cfg.threads < 1) throw InputError("threads", "must be >= 1, got " + std::to_string(cfg.threads));
  if (cfg.reorder_every_steps < 1) throw InputError("reorder_every_steps", "must be >= 1");
  cfg.motion.validate("motion");
  if (p.size() >= std::numeric_limits<std::uint32_t>::max()) throw InputError("particles", "too many particles");
  const auto types = p.types();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (types[i] >= cfg.materials.size()) {
      throw InputError("particle " + std::to_string(p.ids()[i]), "type " + std::to_string(types[i]) + " has no material");
    }
  }
  std::vector<std::int64_t> ids(p.ids().begin(), p.ids().end());
  std::sort(ids.begin(), ids.end());
  if (auto it = std::adjacent_find(ids.begin(), ids.end()); it != ids.end()) {
    throw InputError("particle " + std::to_string(*it), "duplicate particle id");
  }
}

void Simulation::Impl::choose_adhesion() {
  adhesion = cfg.model.adhesion;
  PhysicsTerm term{"adhesion", std::string(to_string(adhesion)), adhesion != AdhesionModel::none, ""};
  double wmax = 0.0;
  for (const auto& a : cfg.materials) {
    for (const auto& b : cfg.materials) wmax = std::max(wmax, 2.0 * mix(cfg.mixing.surface_energy, a.surface_energy_j_m2, b.surface_energy_j_m2));
    for (const auto& b : cfg.wall_materials) wmax = std::max(wmax, 2.0 * mix(cfg.mixing.surface_energy, a.surface_energy_j_m2, b.surface_energy_j_m2));
  }
  if (adhesion == AdhesionModel::automatic) {
    // Bond number of the smallest particle on a wall (R* = r): the largest adhesive pull,
    // max(JKR 1.5 pi w R*, van der Waals at contact 2 pi w R*) = 2 pi w r, against its weight.
    double bo = 0.0;
    const double g = norm(cfg.gravity_m_s2);
    if (!p.empty()) {
      std::size_t k = 0;
      const auto r = p.radii();
      for (std::size_t i = 1; i < p.size(); ++i) if (r[i] < r[k]) k = i;
      const double pull = 2.0 * std::numbers::pi * wmax * r[k];
      bo = g > 0.0 ? pull / (p.masses()[k] * g) : (pull > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
    }
    if (bo < cfg.model.auto_bond_threshold) {
      adhesion = AdhesionModel::none;
      term = {"adhesion", "none", false, "auto: Bond number " + fmt_g(bo) + " < " + fmt_g(cfg.model.auto_bond_threshold) +
                                             ", adhesion cannot matter (JKR and van der Waals skipped)"};
    } else {
      adhesion = AdhesionModel::jkr_vdw;
      term = {"adhesion", "jkr_vdw", true, "auto: Bond number " + fmt_g(bo) + " >= " + fmt_g(cfg.model.auto_bond_threshold)};
    }
  } else if (adhesion != AdhesionModel::none && wmax == 0.0) {
    // Every law here scales with w (JKR pull-off 1.5 pi w R*, Hamaker A_H = 24 pi D_min^2 w/2):
    // with w = 0 for every pair and wall they add no force, and JKR's contact radius reduces to
    // Hertz's. Compiling them in would still run the Newton solve for a on every contact (0.54x
    // the baseline, docs/performance.md), so the requested term is compiled out, as `auto` does.
    term = {"adhesion", "none", false,
            "requested " + std::string(to_string(adhesion)) + ", but w = 0 J/m^2 for every pair: no adhesive force, compiled out"};
    adhesion = AdhesionModel::none;
  } else if (adhesion != AdhesionModel::none) {
    term.reason = "requested; w_max = " + fmt_g(wmax) + " J/m^2";
  } else {
    term.reason = "not requested";
  }
  const auto& m = cfg.model;
  terms = {{"gravity", "uniform", norm(cfg.gravity_m_s2) > 0.0, "g = " + fmt_g(norm(cfg.gravity_m_s2)) + " m/s^2"},
           {"normal", std::string(to_string(m.normal)), true, "always"},
           {"tangential", std::string(to_string(m.tangential)), m.tangential != TangentialModel::none,
            m.tangential != TangentialModel::none ? "requested" : "not requested"},
           {"rolling", std::string(to_string(m.rolling)), m.rolling != RollingModel::none,
            m.rolling != RollingModel::none ? "requested" : "not requested"},
           term,
           {"walls", std::to_string(cfg.walls.size()), !cfg.walls.empty(), cfg.walls.empty() ? "none configured" : "configured"},
           {"wall_motion", cfg.motion.moves() ? "moving" : "static", cfg.motion.moves(),
            cfg.motion.moves() ? "container motion configured" : "no motion: wall velocity is zero"}};
}

void Simulation::Impl::choose_dt() {
  // Stable estimate: min over types of rayleigh_fraction t_R and t_H / hertz_steps (or t_c / steps
  // for the linear law), at the smallest particle of each type.
  double tr_min = std::numeric_limits<double>::infinity(), th_min = tr_min;
  const auto r = p.radii();
  const auto m = p.masses();
  const auto t = p.types();
  for (std::size_t type = 0; type < cfg.materials.size(); ++type) {
    std::size_t k = p.size();
    for (std::size_t i = 0; i < p.size(); ++i) if (t[i] == type && (k == p.size() || r[i] < r[k])) k = i;
    if (k == p.size()) continue;
    const auto& mat = cfg.materials[type];
    const double rho = p.density(k);
    const double ystar = effective_youngs_modulus(mat.youngs_modulus_pa, mat.poisson_ratio, mat.youngs_modulus_pa, mat.poisson_ratio);
    if (cfg.model.normal == NormalModel::linear_spring_dashpot) {
      th_min = std::min(th_min, linear_contact_time(0.5 * m[k], cfg.model.linear_stiffness_n_m, mat.restitution));
    } else {
      tr_min = std::min(tr_min, rayleigh_time(r[k], rho, mat.youngs_modulus_pa, mat.poisson_ratio));
      th_min = std::min(th_min, hertz_contact_time(0.5 * m[k], 0.5 * r[k], ystar, cfg.dt.hertz_speed_m_s));
    }
  }
  const double by_rayleigh = cfg.dt.rayleigh_fraction * tr_min;
  const double by_hertz = th_min / cfg.dt.hertz_steps;
  dt_stable_estimate = std::min(by_rayleigh, by_hertz);
  if (!std::isfinite(dt_stable_estimate)) dt_stable_estimate = 1e-6;
  const std::string hertz_name = cfg.model.normal == NormalModel::linear_spring_dashpot ? "t_c" : "t_H(" + fmt_g(cfg.dt.hertz_speed_m_s) + " m/s)";
  if (cfg.dt.fixed_s > 0.0) {
    dt = cfg.dt.fixed_s;
    dt_reason = "fixed: dt = " + fmt_g(dt) + " s (= " + fmt_g(dt / tr_min) + " t_R; " + hertz_name + "/dt = " + fmt_g(th_min / dt) + " steps per contact)";
  } else {
    dt = dt_stable_estimate;
    if (by_rayleigh <= by_hertz) {
      dt_reason = "auto: dt = " + fmt_g(cfg.dt.rayleigh_fraction) + " t_R = " + fmt_g(dt) + " s (Rayleigh limit, t_R = " +
                  fmt_g(tr_min) + " s of the smallest particle; " + hertz_name + "/" + fmt_g(cfg.dt.hertz_steps) + " = " + fmt_g(by_hertz) + " s is larger)";
    } else {
      dt_reason = "auto: dt = " + hertz_name + "/" + fmt_g(cfg.dt.hertz_steps) + " = " + fmt_g(dt) + " s (contact-time limit; " +
                  fmt_g(cfg.dt.rayleigh_fraction) + " t_R = " + fmt_g(by_rayleigh) + " s is larger)";
    }
  }
  spdlog::info("sim: {}", dt_reason);
}

void Simulation::Impl::make_kernel() {
  detail::MaterialTables tab;
  tab.types = cfg.materials.size();
  tab.wall_materials = cfg.wall_materials.size();
  // Reference pair per type for A_n: the mean particle of the type (equal spheres: m* = m/2).
  std::vector<double> rsum(tab.types, 0.0), msum(tab.types, 0.0), cnt(tab.types, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    rsum[p.types()[i]] += p.radii()[i];
    msum[p.types()[i]] += p.masses()[i];
    cnt[p.types()[i]] += 1.0;
  }
  auto ref = [&](std::size_t type, double& r, double& mm) {
    r = cnt[type] > 0.0 ? rsum[type] / cnt[type] : 1e-4;
    mm = cnt[type] > 0.0 ? msum[type] / cnt[type] : 1e-6;
  };
  for (std::size_t a = 0; a < tab.types; ++a) {
    for (std::size_t b = 0; b < tab.types; ++b) {
      double ra, ma, rb, mb;
      ref(a, ra, ma);
      ref(b, rb, mb);
      tab.pair.push_back(detail::make_pair_material(cfg.materials[a], cfg.materials[b], cfg.mixing, cfg.model,
                                                    ma * mb / (ma + mb), ra * rb / (ra + rb)));
    }
  }
  for (std::size_t a = 0; a < tab.types; ++a) {
    for (std::size_t w = 0; w < tab.wall_materials; ++w) {
      double ra, ma;
      ref(a, ra, ma);
      tab.wall.push_back(detail::make_pair_material(cfg.materials[a], cfg.wall_materials[w], cfg.mixing, cfg.model, ma, ra));
    }
  }
  if (cfg.model.normal == NormalModel::hertz_brilliantov && !tab.pair.empty()) {
    terms[1].reason = "A_n = " + fmt_g(tab.pair.front().brilliantov_an_s) + " s from e = " + fmt_g(tab.pair.front().restitution) +
                      " at " + fmt_g(cfg.model.reference_speed_m_s) + " m/s";
  }
  kernel = detail::make_kernel(cfg.model.normal, cfg.model.tangential, cfg.model.rolling, adhesion, tab);
}

void Simulation::Impl::update_walls(double inT) {
  const Vec3 d = cfg.motion.displacement(inT);
  const Vec3 v = cfg.motion.velocity(inT);
  walls.resize(cfg.walls.size());
  for (std::size_t w = 0; w < cfg.walls.size(); ++w) {
    const auto& s = cfg.walls[w];
    auto& rt = walls[w];
    rt.kind = s.kind;
    rt.normal = s.normal;
    rt.radius_m = s.radius_m;
    rt.material = s.material;
    rt.point = s.moves ? s.point + d : s.point;
    rt.velocity_m_s = s.moves ? v : Vec3{};
  }
}

void Simulation::Impl::rebuild() {
  kernel->rebuild(p, walls, skin, cfg.threads);
  const auto pos = p.positions();
  ref_pos.assign(pos.begin(), pos.end());
  wall_disp_at_build = cfg.motion.displacement(time);
  ++rebuilds;
}

void Simulation::Impl::reorder() {
  // Spatial order: sort by cell of a grid one particle diameter wide (z-major).
  const double cell = 2.0 * p.max_radius() + skin;
  const auto pos = p.positions();
  Vec3 lo{1e300, 1e300, 1e300};
  for (const auto& x : pos) lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    auto c = [&](double x, double l) {
      const double v = std::floor((x - l) / cell);
      return static_cast<std::uint64_t>(std::clamp(v, 0.0, 2097151.0));
    };
    key[i] = {(c(pos[i].z, lo.z) << 42) | (c(pos[i].y, lo.y) << 21) | c(pos[i].x, lo.x), static_cast<std::uint32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> order(p.size());
  bool identity = true;
  for (std::size_t k = 0; k < p.size(); ++k) {
    order[k] = key[k].second;
    identity = identity && order[k] == k;
  }
  if (identity) return;
  p.permute(order);
  kernel->permute(order);
}

void Simulation::Impl::compute_forces() {
  stats = kernel->compute(p, walls, cfg.gravity_m_s2, dt, cfg.threads);
  peak_overlap = std::max(peak_overlap, stats.max_overlap_ratio);
  if (!(stats.max_overlap_ratio <= cfg.stability.max_overlap_ratio)) {
    fail("overlap/radius " + fmt_g(stats.max_overlap_ratio) + " exceeds the limit " + fmt_g(cfg.stability.max_overlap_ratio));
  }
}

KineticEnergy Simulation::Impl::kinetic() const {
  const std::size_t n = p.size();
  const std::size_t chunks = (n + cKeChunk - 1) / cKeChunk;
  std::vector<double> tr(chunks, 0.0), ro(chunks, 0.0);
  const auto v = p.velocities();
  const auto w = p.angular_velocities();
  const auto m = p.masses();
  const auto ii = p.inverse_inertias();
#pragma omp parallel for num_threads(cfg.threads) schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    double a = 0.0, b = 0.0;
    for (std::size_t i = c * cKeChunk; i < std::min(n, (c + 1) * cKeChunk); ++i) {
      a += m[i] * norm2(v[i]);
      b += norm2(w[i]) / ii[i];
    }
    tr[c] = a;
    ro[c] = b;
  }
  KineticEnergy ke;
  for (std::size_t c = 0; c < chunks; ++c) {
    ke.translational_j += 0.5 * tr[c];
    ke.rotational_j += 0.5 * ro[c];
  }
  return ke;
}

void Simulation::Impl::check_energy() const {
  const double ke = kinetic().total_j();
  if (!std::isfinite(ke)) fail("kinetic energy is not finite (NaN or overflow)");
  if (ke > cfg.stability.energy_factor * energy_budget) {
    fail("energy runaway: kinetic energy " + fmt_g(ke) + " J exceeds " + fmt_g(cfg.stability.energy_factor) +
         " x the energy budget " + fmt_g(energy_budget) + " J");
  }
}

Simulation::Simulation(EngineConfig inConfig, ParticleStore inParticles, bool inForcesValid) : mImpl(std::make_unique<Impl>()) {
  Impl& s = *mImpl;
  s.cfg = std::move(inConfig);
  s.p = std::move(inParticles);
  s.validate();
  s.choose_adhesion();
  s.choose_dt();
  s.skin = s.cfg.skin_m > 0.0 ? s.cfg.skin_m : 0.4 * s.p.min_radius();
  if (s.p.empty()) s.skin = s.cfg.skin_m > 0.0 ? s.cfg.skin_m : 1e-5;
  s.make_kernel();
  // Energy budget for the runaway check: kinetic + potential energy above the lowest particle
  // + the kinetic energy the bed would have at twice the container's peak speed.
  {
    const double g = norm(s.cfg.gravity_m_s2);
    const Vec3 gd = g > 0.0 ? (1.0 / g) * s.cfg.gravity_m_s2 : Vec3{};
    double hmin = std::numeric_limits<double>::infinity();
    for (const auto& x : s.p.positions()) hmin = std::min(hmin, -dot(gd, x));
    double pe = 0.0;
    for (std::size_t i = 0; i < s.p.size(); ++i) pe += s.p.masses()[i] * g * (-dot(gd, s.p.positions()[i]) - hmin);
    const double vw = 2.0 * s.cfg.motion.peak_speed();
    s.energy_budget = s.kinetic().total_j() + pe + 0.5 * s.p.total_mass() * vw * vw +
                      s.p.total_mass() * g * 2.0 * s.p.max_radius() +
                      0.5 * s.p.total_mass() * 0.1 * 0.1;  // floor: 0.1 m/s, e.g. adhesion without gravity
  }
  s.walls_move_together = std::all_of(s.cfg.walls.begin(), s.cfg.walls.end(), [](const WallSpec& w) { return w.moves; });
  s.update_walls(s.time);
  s.rebuild();
  if (!inForcesValid) s.compute_forces();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::restore(double inTime_s, std::int64_t inStep, const std::vector<ContactRecord>& inContacts) {
  restore(inTime_s, inStep, inContacts, inTime_s, inStep);
}

void Simulation::restore(double inTime_s, std::int64_t inStep, const std::vector<ContactRecord>& inContacts,
                         double inTimeOrigin_s, std::int64_t inStepOrigin) {
  Impl& s = *mImpl;
  s.time = inTime_s;
  s.step = inStep;
  s.time0 = inTimeOrigin_s;
  s.step0 = inStepOrigin;
  // The origin only holds with the same dt (a new stage may choose another): otherwise the
  // clock restarts at this point.
  if (!(s.time0 + static_cast<double>(s.step - s.step0) * s.dt == s.time)) {
    s.time0 = s.time;
    s.step0 = s.step;
  }
  s.kernel->restore(s.p, inContacts);
  s.update_walls(s.time);
  s.rebuild();
}

void Simulation::step(std::int64_t inSteps) {
  Impl& s = *mImpl;
  const std::size_t n = s.p.size();
  const double dt = s.dt;
  const double half = 0.5 * dt;
  const double limit2 = 0.25 * s.skin * s.skin;
  const int threads = s.cfg.threads;
  for (std::int64_t k = 0; k < inSteps; ++k) {
    auto pos = s.p.positions();
    auto vel = s.p.velocities();
    auto omg = s.p.angular_velocities();
    const auto f = std::as_const(s.p).forces();
    const auto t = std::as_const(s.p).torques();
    const auto im = s.p.inverse_masses();
    const auto ii = s.p.inverse_inertias();
    // The lists stay valid while no particle has moved more than skin / 2 relative to every
    // wall and to every other particle's frame. Where all walls move with the container, that is
    // measured in the container's frame (x - c, c the walls' displacement since the build): a
    // pair's distance changes by at most |d_i - c| + |d_j - c| and a particle's distance to a
    // translated wall by |d_i - c|, so the bound holds for any c. A bed vibrated as a whole then
    // rebuilds as often as at rest, not each time the container has moved a quarter skin
    // (docs/performance.md "The twin's default prediction", change 3). Otherwise c = 0 and the walls'
    // own displacement is added.
    const double t_next = s.time0 + static_cast<double>(s.step + 1 - s.step0) * dt;
    const Vec3 wall_moved = s.cfg.motion.displacement(t_next) - s.wall_disp_at_build;
    const Vec3 frame = s.walls_move_together ? wall_moved : Vec3{};
    // First half kick and drift (Eq. 9-10).
    double maxd2 = 0.0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : maxd2)
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] += (half * im[i]) * f[i];
      omg[i] += (half * ii[i]) * t[i];
      pos[i] += dt * vel[i];
      maxd2 = std::max(maxd2, norm2(pos[i] - s.ref_pos[i] - frame));
    }
    ++s.step;
    s.time = t_next;
    s.update_walls(s.time);
    const double wd = s.walls_move_together ? 0.0 : norm(wall_moved);
    if (s.step % s.cfg.reorder_every_steps == 0) {
      s.reorder();
      s.rebuild();
    } else if (!(std::sqrt(maxd2) + wd <= 0.5 * s.skin) || !(maxd2 <= limit2)) {
      s.rebuild();
    }
    s.compute_forces();
    // Second half kick.
    {
      auto vel2 = s.p.velocities();
      auto omg2 = s.p.angular_velocities();
      const auto f2 = std::as_const(s.p).forces();
      const auto t2 = std::as_const(s.p).torques();
      const auto im2 = s.p.inverse_masses();
      const auto ii2 = s.p.inverse_inertias();
#pragma omp parallel for num_threads(threads) schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        vel2[i] += (half * im2[i]) * f2[i];
        omg2[i] += (half * ii2[i]) * t2[i];
      }
    }
    if (s.step % s.cfg.stability.check_every_steps == 0) s.check_energy();
  }
}

double Simulation::time_s() const noexcept { return mImpl->time; }
std::int64_t Simulation::step_count() const noexcept { return mImpl->step; }
double Simulation::dt_s() const noexcept { return mImpl->dt; }
double Simulation::time_origin_s() const noexcept { return mImpl->time0; }
std::int64_t Simulation::step_origin() const noexcept { return mImpl->step0; }
const std::string& Simulation::dt_reason() const noexcept { return mImpl->dt_reason; }
KineticEnergy Simulation::kinetic_energy() const { return mImpl->kinetic(); }
double Simulation::max_overlap_ratio() const noexcept { return mImpl->stats.max_overlap_ratio; }
double Simulation::peak_overlap_ratio() const noexcept { return mImpl->peak_overlap; }
std::size_t Simulation::contact_count() const noexcept { return mImpl->stats.pair_contacts; }
std::size_t Simulation::wall_contact_count() const noexcept { return mImpl->stats.wall_contacts; }
const std::vector<PhysicsTerm>& Simulation::physics_terms() const noexcept { return mImpl->terms; }
const ParticleStore& Simulation::particles() const noexcept { return mImpl->p; }
const EngineConfig& Simulation::config() const noexcept { return mImpl->cfg; }
int Simulation::threads() const noexcept { return mImpl->cfg.threads; }
std::int64_t Simulation::rebuild_count() const noexcept { return mImpl->rebuilds; }
std::vector<ContactRecord> Simulation::contacts() const { return mImpl->kernel->contacts(mImpl->p); }

std::size_t Simulation::particles_lost() const {
  const Impl& s = *mImpl;
  std::size_t lost = 0;
  const auto pos = s.p.positions();
  const auto r = s.p.radii();
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    bool out = !(std::isfinite(pos[i].x) && std::isfinite(pos[i].y) && std::isfinite(pos[i].z));
    for (const auto& w : s.walls) {
      if (w.kind == WallSpec::Kind::plane) {
        out = out || dot(pos[i] - w.point, w.normal) < -r[i];
      } else {
        const double dx = pos[i].x - w.point.x, dy = pos[i].y - w.point.y;
        out = out || std::sqrt(dx * dx + dy * dy) > w.radius_m + r[i];
      }
    }
    lost += out ? 1 : 0;
  }
  return lost;
}

std::vector<WallState> Simulation::walls() const {
  std::vector<WallState> out;
  const Vec3 d = mImpl->cfg.motion.displacement(mImpl->time);
  const Vec3 v = mImpl->cfg.motion.velocity(mImpl->time);
  for (const auto& w : mImpl->cfg.walls) out.push_back({w, w.moves ? d : Vec3{}, w.moves ? v : Vec3{}});
  return out;
}

std::size_t Simulation::memory_bytes() const {
  const Impl& s = *mImpl;
  return s.p.memory_bytes() + s.kernel->memory_bytes() + s.ref_pos.capacity() * sizeof(Vec3);
}

void Simulation::zero_velocities() {
  for (auto& v : mImpl->p.velocities()) v = {};
  for (auto& w : mImpl->p.angular_velocities()) w = {};
}

}  // namespace rigtwin::sim
