// Engine rates by N and by physics term (issue 6, "Benchmarks"): the S1 law (s1_bed.hpp) on
//  - the settle scene: the settled bed at rest, walls static;
//  - the vibrate scene: the same bed with the whole container shaken along z,
//    S = A sin(2 pi f t), f = 100 Hz, Gamma = A (2 pi f)^2 / g = 2.5 (A = 62 um), as the rig does
//    (the seed paper's Gamma range; peer-scene.md S2 shakes the floor at Gamma 0.36);
// for N = 1 000, 10 000, 100 000 (scaled_beds.hpp: the core of the settled 10 000 bed, that bed,
// ten copies of it stacked) at 1 and 2 threads, and on the 10 000 bed, 1 thread, with each
// physics term switched: rolling (none/cdt/epsd), tangential history (none/mindlin), adhesion
// (none, auto skipped, vdw, jkr, jkr_vdw, auto active, jkr at gamma = 0), wall motion (static,
// moving at zero amplitude, moving).
// A term that is "none" or skipped is compiled out of the kernel (simulation.hpp), so its row must
// match the baseline within the repetitions' spread.
// Counters: particle_steps_per_s and contacts_per_s (wall clock), particle_steps_per_cpu_s
// (process CPU, std::clock: the machine is shared), bytes_per_particle, contacts_per_particle,
// phi (peer region of peers/phi.py at the start), bed_end_max_speed_m_s (how near to rest the bed
// was made: the fastest sphere when its relaxation stopped; the settled 10 000 bed keeps its
// velocities, the others are zeroed after it).
//   build/bench/sim_scaling_bench --benchmark_repetitions=3 --benchmark_format=json
#include <benchmark/benchmark.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <ctime>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/measure.hpp"
#include "scaled_beds.hpp"

namespace {

using namespace rigtwin::sim;
using rigtwin::bench::cR_m;
using rigtwin::bench::s1_config;
using rigtwin::bench::scaled_bed;

constexpr double cShakeHz = 100.0;
constexpr double cGamma = 2.5;

void shake(EngineConfig& ioC, double inGamma) {
  const double w = 2.0 * std::numbers::pi * cShakeHz;
  SineMotion z;
  z.amplitude_m = inGamma * 9.81 / (w * w);
  z.frequency_hz = cShakeHz;
  ioC.motion.axes[2] = z;
}

// 5e6 particle-steps an iteration (0.5-1.5 s at 4-10 M/s), never below 50 steps.
std::int64_t steps_per_iteration(std::size_t inN) {
  return std::max<std::int64_t>(50, static_cast<std::int64_t>(5e6 / static_cast<double>(inN)));
}

// Runs the bed of N under the configuration (walls in a container of the bed's own radius).
void run_bed(benchmark::State& ioState, std::size_t inN, int inThreads, const std::function<void(EngineConfig&)>& inEdit) {
  const auto& bed = scaled_bed(inN);
  EngineConfig cfg = s1_config(inThreads, bed.container_radius_m);
  inEdit(cfg);
  Simulation sim(cfg, bed.particles);
  sim.step(cfg.motion.moves() ? 1250 : 200);  // warm the lists; a shaken bed a quarter period
  const std::int64_t chunk = steps_per_iteration(inN);
  std::int64_t steps = 0;
  double contact_steps = 0.0;
  std::clock_t cpu = 0;
  for (auto _ : ioState) {
    const std::clock_t c0 = std::clock();
    sim.step(chunk);
    cpu += std::clock() - c0;
    steps += chunk;
    contact_steps += static_cast<double>(sim.contact_count() + sim.wall_contact_count()) * static_cast<double>(chunk);
  }
  const double n = static_cast<double>(sim.particles().size());
  const double cpu_s = static_cast<double>(cpu) / CLOCKS_PER_SEC;
  ioState.counters["particle_steps_per_s"] = benchmark::Counter(n * static_cast<double>(steps), benchmark::Counter::kIsRate);
  ioState.counters["contacts_per_s"] = benchmark::Counter(contact_steps, benchmark::Counter::kIsRate);
  ioState.counters["particle_steps_per_cpu_s"] = cpu_s > 0.0 ? n * static_cast<double>(steps) / cpu_s : 0.0;
  ioState.counters["bytes_per_particle"] = static_cast<double>(sim.memory_bytes()) / n;
  ioState.counters["contacts_per_particle"] = static_cast<double>(sim.contact_count()) / n;
  const SphereArrays a = sphere_arrays(bed.particles);
  ioState.counters["phi"] = peer_packing_fraction(a.span(), bed.container_radius_m, 0.0, 2.0 * cR_m).packing_fraction;
  ioState.counters["bed_end_max_speed_m_s"] = bed.end_max_speed_m_s;
  ioState.counters["N"] = n;
}

struct Term {
  const char* name;
  std::function<void(EngineConfig&)> edit;
};

// Surface energies: 0.01 J/m^2 gives a Bond number ~13 on a wall (adhesion matters);
// 5e-6 J/m^2 gives 0.006 < auto_bond_threshold 0.01, so "auto" compiles adhesion out.
void adhesion(EngineConfig& ioC, AdhesionModel inModel, double inGamma_j_m2) {
  ioC.model.adhesion = inModel;
  for (auto* ms : {&ioC.materials, &ioC.wall_materials})
    for (MaterialProps& m : *ms) m.surface_energy_j_m2 = inGamma_j_m2;
}

std::vector<Term> terms() {
  return {
      {"baseline_s1", [](EngineConfig&) {}},
      {"rolling:none", [](EngineConfig& c) { c.model.rolling = RollingModel::none; }},
      {"rolling:epsd", [](EngineConfig& c) { c.model.rolling = RollingModel::epsd; }},
      {"tangential:none", [](EngineConfig& c) { c.model.tangential = TangentialModel::none; }},
      {"adhesion:auto_skipped", [](EngineConfig& c) { adhesion(c, AdhesionModel::automatic, 5e-6); }},
      {"adhesion:jkr_gamma0", [](EngineConfig& c) { adhesion(c, AdhesionModel::jkr, 0.0); }},
      {"adhesion:vdw", [](EngineConfig& c) { adhesion(c, AdhesionModel::vdw, 0.01); }},
      {"adhesion:jkr", [](EngineConfig& c) { adhesion(c, AdhesionModel::jkr, 0.01); }},
      {"adhesion:jkr_vdw", [](EngineConfig& c) { adhesion(c, AdhesionModel::jkr_vdw, 0.01); }},
      {"adhesion:auto_active", [](EngineConfig& c) { adhesion(c, AdhesionModel::automatic, 0.01); }},
      {"walls:moving_zero_amplitude", [](EngineConfig& c) { shake(c, 0.0); }},
      {"walls:moving_gamma2.5", [](EngineConfig& c) { shake(c, cGamma); }},
      {"all_terms_off", [](EngineConfig& c) {
         c.model.rolling = RollingModel::none;
         c.model.tangential = TangentialModel::none;
       }},
  };
}

void register_all() {
  for (const std::size_t n : {1000, 10000, 100000})
    for (const int threads : {1, 2})
      for (const bool vibrate : {false, true}) {
        const std::string name = std::string(vibrate ? "BM_Vibrate" : "BM_Settle") + "/N:" + std::to_string(n) +
                                 "/threads:" + std::to_string(threads);
        benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& s) {
          run_bed(s, n, threads, [=](EngineConfig& c) { if (vibrate) shake(c, cGamma); });
        })->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
      }
  for (const Term& t : terms()) {
    const std::string name = std::string("BM_Term/") + t.name;
    benchmark::RegisterBenchmark(name.c_str(), [edit = t.edit](benchmark::State& s) { run_bed(s, 10000, 1, edit); })
        ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  // The engine logs through spdlog's default logger, to stdout; stdout carries the JSON alone.
  spdlog::set_default_logger(spdlog::stderr_color_mt("scaling"));
  spdlog::set_level(spdlog::level::warn);
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
