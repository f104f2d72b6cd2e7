// DEM engine throughput on the peer S1 scene (shared/peer-scene.md): 300 um spheres of soft 316L
// (Y = 5e7 Pa), Hertz-Mindlin restitution damping e = 0.5, Mindlin history mu = 0.3, CDT rolling
// mu_r = 0.015, dt = 2e-6 s, skin 60 um, vertical cylinder R = 3 mm with a floor.
// The bed (s1_bed.hpp) is generated here and settled in the benchmark's set-up, so it needs no
// scene code. N and physics-term scaling: sim_scaling_bench.cpp.
// Counters: particle_steps_per_s (LIGGGHTS 3.8 ran 4.6e6 on one core of this kind of machine)
// and bytes_per_particle (target < 400).
//   build-*/bench/sim_engine_bench --benchmark_filter=Settled
#include <benchmark/benchmark.h>

#include <memory>

#include "s1_bed.hpp"

namespace {

using namespace rigtwin::sim;
using rigtwin::bench::initial_bed;
using rigtwin::bench::s1_config;
using rigtwin::bench::settled_bed;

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
