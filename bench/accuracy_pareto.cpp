// Run time against error (issue 6, "Run time against error"): for dt = 0.05 ... 0.4 of the
// Rayleigh time t_R and Young's moduli 1e7, 1e8, 1e9 Pa and the real 316L value 1.93e11 Pa, the
// error of (a) the restitution coefficient and contact time of a binary collision against an
// independent integration (pareto_collision.hpp) and (b) the settled and vibrated packing fraction
// of a small bed against a converged run at 0.025 t_R and the same Y (pareto_bed.hpp), with the
// wall and CPU seconds of each run. Prints one JSON document on stdout (the log goes to stderr);
// bench/pareto_plot.py turns it into docs/pareto.svg and the table of docs/performance.md.
//   build/bench/accuracy_pareto [--quick | --smoke] > pareto.json
// --quick: collisions at every point, beds at Y = 1e7 Pa only (reference 0.05 t_R): < 1 min. --smoke: one collision and one bed point (the CTest check), a few seconds.
// The full run: 6 min CPU on the 2-core CI machine (369 s, 2026-12-14; 25 min wall when loaded).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "pareto_bed.hpp"
#include "pareto_collision.hpp"

namespace {

using nlohmann::json;
using namespace rigtwin;

struct Plan {
  std::string mode = "full";
  std::vector<double> youngs_pa{1e7, 1e8, 1e9, 1.93e11};
  std::vector<double> fractions{0.05, 0.1, 0.2, 0.3, 0.4};
  double reference_fraction = 0.025;
  double bed_max_youngs_pa = 1e9;   ///< beds above this are skipped (cost ~ sqrt(Y))
  bool spread = true;               ///< a second seed at the reference dt (Y <= 1e8)
};

Plan plan_for(std::string_view inMode) {
  Plan p;
  p.mode = std::string(inMode);
  if (inMode == "quick") {
    p.bed_max_youngs_pa = 1e7;
    p.reference_fraction = 0.05;
    p.spread = false;
  } else if (inMode == "smoke") {
    p.youngs_pa = {1e7};
    p.fractions = {0.4};
    p.reference_fraction = 0.2;
    p.bed_max_youngs_pa = 1e7;
    p.spread = false;
  }
  return p;
}

json bed_json(const bench::BedResult& inR) {
  return {{"phi_settled", inR.phi_settled},       {"phi_vibrated", inR.phi_vibrated},
          {"contacts_per_particle", inR.contacts_per_particle}, {"steps", inR.steps},
          {"particles", inR.particles},           {"wall_s", inR.wall_s},
          {"cpu_s", inR.cpu_s},                   {"particle_steps_per_cpu_s", static_cast<double>(inR.particles) * static_cast<double>(inR.steps) / inR.cpu_s}};
}

// The bed at one dt, or the reason it did not finish.
json try_bed(const bench::BedSpec& inB, double inY, double inDt, std::uint64_t inSeed, bench::BedResult* outR) {
  try {
    *outR = bench::run_bed(inB, inY, inDt, inSeed);
    return bed_json(*outR);
  } catch (const sim::InstabilityError& e) {
    return {{"unstable", e.what()}};
  }
}

// The engine's automatic step for this material (config.hpp, TimeStepChoice defaults):
// min(0.2 t_R, t_H(1 m/s) / 30).
json default_dt(const bench::Sphere316& inS, double inY, double inTr) {
  const double ystar = sim::effective_youngs_modulus(inY, inS.poisson, inY, inS.poisson);
  const sim::TimeStepChoice d{};
  const double by_hertz = sim::hertz_contact_time(0.5 * inS.mass_kg(), 0.5 * inS.radius_m, ystar, d.hertz_speed_m_s) / d.hertz_steps;
  const double dt = std::min(d.rayleigh_fraction * inTr, by_hertz);
  return {{"dt_s", dt}, {"fraction_of_rayleigh", dt / inTr},
          {"limit", dt == by_hertz ? "t_H(1 m/s)/30" : "0.2 t_R"}};
}

json run_youngs(const Plan& inP, double inY) {
  const bench::Sphere316 sphere;
  constexpr double cImpact_m_s = 0.5;  // peers/README measures e at 0.5 m/s
  const double tr = sim::rayleigh_time(sphere.radius_m, sphere.density_kg_m3, inY, sphere.poisson);
  const bench::CollisionResult ref = bench::reference_collision(sphere, inY, cImpact_m_s);
  json out = {{"youngs_modulus_pa", inY}, {"rayleigh_time_s", tr}, {"default_time_step", default_dt(sphere, inY, tr)},
              {"collision_reference", {{"restitution", ref.restitution}, {"contact_time_s", ref.contact_time_s},
                                       {"method", "RK4, t_H/20000 steps, same force law"}}}};
  const bench::BedSpec bed;
  const bool beds = inY <= inP.bed_max_youngs_pa;
  bench::BedResult bref;
  if (beds) {
    std::cerr << "bed reference Y = " << inY << " at " << inP.reference_fraction << " t_R\n";
    out["bed_reference"] = try_bed(bed, inY, inP.reference_fraction * tr, 12345, &bref);
    out["bed_reference"]["dt_fraction_of_rayleigh"] = inP.reference_fraction;
    if (inP.spread && inY <= 1e8) {
      bench::BedResult other;
      json s = try_bed(bed, inY, inP.reference_fraction * tr, 54321, &other);
      s["phi_settled_spread"] = std::abs(other.phi_settled - bref.phi_settled);
      s["phi_vibrated_spread"] = std::abs(other.phi_vibrated - bref.phi_vibrated);
      s["what"] = "insertion seed 54321 instead of 12345 at the reference dt";
      out["bed_seed_spread"] = s;
    } else {
      out["bed_seed_spread"] = {{"skipped", inP.spread ? "cost: one more reference run at this Y" : "not in this mode"}};
    }
  }
  if (!beds) out["bed_reference"] = {{"skipped", "no beds at this Y (cost)"}};
  json points = json::array();
  for (const double f : inP.fractions) {
    const double dt = f * tr;
    const bench::CollisionResult c = bench::engine_collision(sphere, inY, cImpact_m_s, dt);
    json pt = {{"dt_fraction_of_rayleigh", f}, {"dt_s", dt}, {"precision", "double"},
               {"collision", {{"impact_speed_m_s", cImpact_m_s}, {"restitution", c.restitution},
                              {"restitution_rel_error", std::abs(c.restitution - ref.restitution) / ref.restitution},
                              {"restitution_vs_nominal", std::abs(c.restitution - sphere.restitution) / sphere.restitution},
                              {"contact_time_s", c.contact_time_s},
                              {"contact_time_rel_error", std::abs(c.contact_time_s - ref.contact_time_s) / ref.contact_time_s},
                              {"steps_per_contact", ref.contact_time_s / dt}, {"wall_s", c.wall_s}, {"cpu_s", c.cpu_s}}}};
    if (!beds) {
      pt["bed"] = {{"skipped", "bed cost grows as sqrt(Y): at " + std::to_string(inY) +
                                   " Pa one bed at 0.05 t_R would take ~1 h CPU here"}};
    } else {
      std::cerr << "bed Y = " << inY << " at " << f << " t_R\n";
      bench::BedResult r;
      json b = try_bed(bed, inY, dt, 12345, &r);
      if (!b.contains("unstable") && !out["bed_reference"].contains("unstable")) {
        b["phi_settled_abs_error"] = std::abs(r.phi_settled - bref.phi_settled);
        b["phi_vibrated_abs_error"] = std::abs(r.phi_vibrated - bref.phi_vibrated);
      }
      pt["bed"] = b;
    }
    points.push_back(pt);
  }
  out["points"] = points;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = "full";
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--quick") mode = "quick";
    else if (a == "--smoke") mode = "smoke";
    else {
      std::cerr << "usage: accuracy_pareto [--quick | --smoke]\n";
      return 2;
    }
  }
  // The engine logs to stdout through spdlog; stdout carries the JSON document alone.
  spdlog::set_default_logger(spdlog::stderr_color_mt("pareto"));
  spdlog::set_level(spdlog::level::warn);
  const Plan plan = plan_for(mode);
  const std::clock_t c0 = std::clock();
  const auto w0 = std::chrono::steady_clock::now();
  json doc = {{"program", "accuracy_pareto"}, {"mode", plan.mode},
              {"precisions", json::array({{{"name", "double"}, {"supported", true}},
                                          {{"name", "float"}, {"supported", false},
                                           {"skipped", "the engine is double only (ParticleStore, kernels, integrator); "
                                                       "there is no float build to measure"}}})},
              {"law", "hertz_mindlin_restitution e = 0.5, Mindlin mu 0.3, CDT mu_r 0.015 (beds), 300 um 316L, "
                      "nu 0.3, rho 7980 kg/m3"},
              {"bed", {{"particles", bench::BedSpec{}.count}, {"container_diameter_m", bench::BedSpec{}.container_diameter_m},
                       {"stages", "settle 0.05 s, vibrate 3 cycles z sine 100 Hz Gamma 2.5, rest 0.015 s"},
                       {"phi_region", "phi.py region, radius 0.7 R_c, 2 d margins"}, {"threads", 1}}},
              {"reference_fraction_of_rayleigh", plan.reference_fraction}};
  json ys = json::array();
  for (const double y : plan.youngs_pa) ys.push_back(run_youngs(plan, y));
  doc["youngs_moduli"] = ys;
  doc["total_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  doc["total_cpu_s"] = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::cout << doc.dump(1) << '\n';
  return 0;
}
