#pragma once
// The small bed of the Pareto run: 1 000 spheres of 300 um 316L (the S1 law of peer-scene.md at a
// chosen Young's modulus) in a 3 mm cylinder, inserted as peers/gen_init.py does (random
// sequential addition at solid fraction 0.25, seed fixed), then three stages of the scene runner:
//   settle 0.05 s (the top falls ~5 mm in 0.03 s; the rest lets the bounces die),
//   vibrate 3 cycles of the whole container, z = A sin(2 pi f t), f = 100 Hz, Gamma = 2.5,
//   rest 0.015 s,
// always the same simulated time, so runs at different dt compare like with like. The bed is
// ~11 d deep: phi is read in the peers/phi.py region (radius 0.7 R_c) with a 2 d margin at the
// floor and the surface (phi.py uses 3 d, which leaves too little here).
// Granular flow is chaotic: two runs that differ in the last bit end in different packings, so
// the error against the reference has a floor, the run-to-run spread, measured by a second
// insertion seed at the reference dt.
#include <chrono>
#include <ctime>
#include <numbers>

#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/measure.hpp"

namespace rigtwin::bench {

struct BedResult {
  double phi_settled = 0.0;
  double phi_vibrated = 0.0;
  double contacts_per_particle = 0.0;  ///< at the end
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  std::size_t particles = 0;
};

struct BedSpec {
  std::int64_t count = 1000;
  double container_diameter_m = 3e-3;
  double settle_s = 0.05;
  double shake_hz = 100.0;
  double gamma = 2.5;
  double cycles = 3.0;
  double rest_s = 0.015;
  double margin_d = 2.0;
};

inline sim::SceneSpec bed_scene(const BedSpec& inB, double inY_pa, double inDt_s, std::uint64_t inSeed) {
  sim::SceneSpec s;
  s.name = "pareto bed";
  sim::MaterialProps m;
  m.name = "316L";
  m.youngs_modulus_pa = inY_pa;
  m.poisson_ratio = 0.3;
  m.density_kg_m3 = 7980.0;
  m.restitution = 0.5;
  m.friction = 0.3;
  m.rolling_friction = 0.015;
  s.materials = {m};
  s.wall_material = m;
  s.time_step.fixed_s = inDt_s;
  s.particles.count = inB.count;
  s.particles.psd = model::SizeDistribution::mono(300e-6);
  s.insertion.seed = inSeed;
  s.insertion.solid_fraction = 0.25;  // 0.30 jams in a 10 d wide cylinder
  s.container.diameter_m = inB.container_diameter_m;
  s.container.height_m = 20e-3;
  s.measure.slab_heights_m = {};
  s.measure.bulk_eq8 = false;
  s.output.series_csv = s.output.dump = s.output.vtk = false;
  sim::StageSpec settle;
  settle.kind = sim::StageSpec::Kind::settle;
  settle.name = "settle";
  settle.max_time_s = inB.settle_s;
  settle.check_interval_s = 5e-3;
  sim::StageSpec shake;
  shake.kind = sim::StageSpec::Kind::vibrate;
  shake.name = "vibrate";
  const double w = 2.0 * std::numbers::pi * inB.shake_hz;
  sim::SineMotion z;
  z.amplitude_m = inB.gamma * 9.81 / (w * w);
  z.frequency_hz = inB.shake_hz;
  shake.motion.axes[2] = z;
  shake.cycles = inB.cycles;
  shake.max_time_s = inB.cycles / inB.shake_hz;
  shake.check_interval_s = 5e-3;
  sim::StageSpec rest;
  rest.kind = sim::StageSpec::Kind::rest;
  rest.name = "rest";
  rest.max_time_s = inB.rest_s;
  rest.check_interval_s = 5e-3;
  s.stages = {settle, shake, rest};
  return s;
}

/// Runs the bed; throws sim::InstabilityError when the step is unstable.
inline BedResult run_bed(const BedSpec& inB, double inY_pa, double inDt_s, std::uint64_t inSeed = 12345) {
  const sim::SceneSpec scene = bed_scene(inB, inY_pa, inDt_s, inSeed);
  BedResult out;
  sim::RunOptions opts;
  // Each stage runs to max_time_s (no early stop), so its last check has steps_done == max_steps.
  opts.on_check = [&](const sim::Simulation& inSim, const sim::StageCheck& inC) {
    if (inC.steps_done != inC.max_steps) return;
    const sim::SphereArrays a = sim::sphere_arrays(inSim.particles());
    double floor_z = 0.0;
    for (const sim::WallState& w : inSim.walls())
      if (w.spec.name == "floor") floor_z = w.displacement_m.z;
    const double phi = sim::peer_packing_fraction(a.span(), 0.5 * inB.container_diameter_m, floor_z, 300e-6, 0.7,
                                                  inB.margin_d).packing_fraction;
    if (inC.stage_index == 0) out.phi_settled = phi;
    if (inC.stage_index == 2) {
      out.phi_vibrated = phi;
      out.contacts_per_particle = static_cast<double>(inSim.contact_count()) / static_cast<double>(a.r.size());
    }
  };
  const std::clock_t c0 = std::clock();
  const auto w0 = std::chrono::steady_clock::now();
  const sim::RunReport rep = sim::run_scene(scene, opts);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  out.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  out.steps = rep.steps;
  out.particles = rep.particles;
  return out;
}

}  // namespace rigtwin::bench
