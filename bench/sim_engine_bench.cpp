// DEM engine throughput on the peer S1 scene (shared/peer-scene.md): 300 um spheres of soft 316L
// (Y = 5e7 Pa), Hertz-Mindlin restitution damping e = 0.5, Mindlin history mu = 0.3, CDT rolling
// mu_r = 0.015, dt = 2e-6 s, skin 60 um, vertical cylinder R = 3 mm with a floor.
// The bed is generated here (random sequential addition at solid fraction 0.30, as
// peers/gen_init.py does) and settled in the benchmark's set-up, so it needs no scene code.
// Counters: particle_steps_per_s (LIGGGHTS 3.8 ran 4.6e6 on one core of this kind of machine)
// and bytes_per_particle (target < 400).
//   build-*/bench/sim_engine_bench --benchmark_filter=Settled
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "rigtwin/sim/simulation.hpp"

namespace {

using namespace rigtwin::sim;

constexpr double cR = 150e-6;
constexpr double cRc = 3e-3;

EngineConfig s1_config(int inThreads) {
  MaterialProps m;
  m.name = "316L-soft";
  m.youngs_modulus_pa = 5e7;
  m.poisson_ratio = 0.3;
  m.density_kg_m3 = 7980.0;
  m.restitution = 0.5;
  m.friction = 0.3;
  m.rolling_friction = 0.015;
  EngineConfig c;
  c.materials = {m};
  c.wall_materials = {m};
  c.model.normal = NormalModel::hertz_mindlin_restitution;
  c.model.tangential = TangentialModel::mindlin_history;
  c.model.rolling = RollingModel::cdt;
  c.dt.fixed_s = 2e-6;
  c.skin_m = 60e-6;
  c.threads = inThreads;
  add_cylinder_container(c, cRc, 0.0, std::nullopt);
  return c;
}

// Random non-overlapping spheres at solid fraction 0.30 (binned for speed).
ParticleStore initial_bed(std::size_t inN) {
  const double vp = 4.0 / 3.0 * std::numbers::pi * cR * cR * cR;
  const double h = static_cast<double>(inN) * vp / (0.30 * std::numbers::pi * cRc * cRc);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cell = 2.0 * cR;
  std::map<std::tuple<int, int, int>, std::vector<Vec3>> bins;
  auto key = [&](const Vec3& x) {
    return std::tuple<int, int, int>{static_cast<int>(std::floor(x.x / cell)), static_cast<int>(std::floor(x.y / cell)),
                                     static_cast<int>(std::floor(x.z / cell))};
  };
  ParticleStore s;
  s.reserve(inN);
  const double rmax = cRc - cR - 0.1 * cR;
  while (s.size() < inN) {
    const double rr = rmax * std::sqrt(u(rng)), th = 2.0 * std::numbers::pi * u(rng);
    const Vec3 x{rr * std::cos(th), rr * std::sin(th), 1.1 * cR + (h - 2.2 * cR) * u(rng)};
    const auto [kx, ky, kz] = key(x);
    bool ok = true;
    for (int dx = -1; dx <= 1 && ok; ++dx)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dz = -1; dz <= 1 && ok; ++dz) {
          auto it = bins.find({kx + dx, ky + dy, kz + dz});
          if (it == bins.end()) continue;
          for (const auto& q : it->second) {
            if (norm2(q - x) < 4.0 * cR * cR) {
              ok = false;
              break;
            }
          }
        }
    if (!ok) continue;
    bins[{kx, ky, kz}].push_back(x);
    ParticleInit p;
    p.radius_m = cR;
    p.density_kg_m3 = 7980.0;
    p.position_m = x;
    s.add(p);
  }
  return s;
}

// A settled bed (0.04 s of S1), made once per N.
const ParticleStore& settled_bed(std::size_t inN) {
  static std::map<std::size_t, ParticleStore> cache;
  auto it = cache.find(inN);
  if (it == cache.end()) {
    Simulation sim(s1_config(2), initial_bed(inN));
    sim.step(20000);
    it = cache.emplace(inN, sim.particles()).first;
  }
  return it->second;
}

void report(benchmark::State& ioState, const Simulation& inSim, std::int64_t inSteps) {
  const double n = static_cast<double>(inSim.particles().size());
  ioState.counters["particle_steps_per_s"] =
      benchmark::Counter(n * static_cast<double>(inSteps), benchmark::Counter::kIsRate);
  ioState.counters["bytes_per_particle"] = static_cast<double>(inSim.memory_bytes()) / n;
  ioState.counters["contacts_per_particle"] = static_cast<double>(inSim.contact_count()) / n;
}

// The settled bed of S1 (what most of the peers' 0.2 s is).
void BM_SettledBed(benchmark::State& ioState) {
  const auto n = static_cast<std::size_t>(ioState.range(0));
  const int threads = static_cast<int>(ioState.range(1));
  Simulation sim(s1_config(threads), settled_bed(n));
  sim.zero_velocities();
  sim.step(200);  // warm the lists
  std::int64_t steps = 0;
  for (auto _ : ioState) {
    sim.step(500);
    steps += 500;
  }
  report(ioState, sim, steps);
}
BENCHMARK(BM_SettledBed)->Args({10000, 1})->Args({10000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The start of S1: free fall and the first impacts from the random loose state.
void BM_S1Start(benchmark::State& ioState) {
  const auto n = static_cast<std::size_t>(ioState.range(0));
  const int threads = static_cast<int>(ioState.range(1));
  const ParticleStore bed = initial_bed(n);
  std::int64_t steps = 0;
  std::unique_ptr<Simulation> last;
  for (auto _ : ioState) {
    ioState.PauseTiming();
    auto sim = std::make_unique<Simulation>(s1_config(threads), bed);
    ioState.ResumeTiming();
    sim->step(2000);
    steps += 2000;
    last = std::move(sim);
  }
  report(ioState, *last, steps);
}
BENCHMARK(BM_S1Start)->Args({10000, 1})->Args({10000, 2})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
