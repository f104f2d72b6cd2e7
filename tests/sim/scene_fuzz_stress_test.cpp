// Fuzzed scenes (issue 6 "thousands of random valid scenes", label "stress"). Valid scenes draw
// every parameter within the ranges docs/scenes.md documents — materials from soft rubber to
// steel, 10 um to 1 mm spheres, every contact-law combination, automatic time steps, shaking in
// three axes — and each must either run its steps with a finite state and no particle lost, or
// stop with a clear error (InstabilityError naming the step and a time step, or InputError
// naming the field, e.g. an insertion that cannot place its spheres). Invalid scenes change
// one key of a valid scene to a value outside its range: each must be rejected with an
// InputError whose message names that key.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"
#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::sim {
namespace {

struct Draw {
  std::mt19937_64 rng;
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double log_uniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  template <class T, std::size_t N>
  const T& pick(const T (&inArr)[N]) { return inArr[static_cast<std::size_t>(integer(0, static_cast<int>(N) - 1))]; }
};

/// One key = value line per field, so that a mutation can replace a single line.
struct SceneText {
  std::vector<std::pair<std::string, std::string>> lines;  // (section-qualified key, "key = value" or header)
  [[nodiscard]] std::string str() const {
    std::ostringstream s;
    for (const auto& [k, l] : lines) s << l << "\n";
    return s.str();
  }
  void set(const std::string& inKey, const std::string& inValue) {
    for (auto& [k, l] : lines) {
      if (k == inKey) l = inKey.substr(inKey.rfind('.') + 1) + " = " + inValue;
    }
  }
};

std::string num(double inV) {
  std::ostringstream s;
  s.precision(6);
  s << std::scientific << inV;
  return s.str();
}

SceneText random_scene(Draw& d, double& outDiameter) {
  SceneText t;
  auto header = [&](const std::string& h) { t.lines.push_back({"", h}); };
  auto kv = [&](const std::string& sec, const std::string& key, const std::string& v) {
    t.lines.push_back({sec + "." + key, key + " = " + v});
  };
  const double diameter = d.log_uniform(10e-6, 1e-3);
  outDiameter = diameter;
  header("[scene]");
  kv("scene", "name", "\"fuzz\"");
  header("[[materials]]");
  kv("materials", "name", "\"m\"");
  kv("materials", "youngs_modulus_pa", num(d.log_uniform(1e6, 2e11)));
  kv("materials", "poisson_ratio", num(d.uniform(0.0, 0.45)));
  kv("materials", "density_kg_m3", num(d.uniform(1000.0, 20000.0)));
  kv("materials", "restitution", num(d.uniform(0.05, 1.0)));
  kv("materials", "friction", num(d.uniform(0.0, 1.0)));
  kv("materials", "rolling_friction", num(d.uniform(0.0, 0.1)));
  kv("materials", "surface_energy_j_m2", num(d.integer(0, 2) == 0 ? d.uniform(0.0, 0.5) : 0.0));
  const char* normals[] = {"\"hertz_mindlin_restitution\"", "\"hertz_brilliantov\"", "\"linear_spring_dashpot\""};
  const char* tangentials[] = {"\"mindlin_history\"", "\"none\""};
  const char* rollings[] = {"\"cdt\"", "\"epsd\"", "\"none\""};
  const char* adhesions[] = {"\"none\"", "\"jkr\"", "\"vdw\"", "\"jkr_vdw\"", "\"auto\""};
  header("[contact]");
  const std::string normal = d.pick(normals);
  kv("contact", "normal", normal);
  kv("contact", "tangential", d.pick(tangentials));
  kv("contact", "rolling", d.pick(rollings));
  kv("contact", "adhesion", d.pick(adhesions));
  if (normal == "\"linear_spring_dashpot\"") kv("contact", "linear_stiffness_n_m", num(d.log_uniform(10.0, 1e5)));
  header("[time_step]");
  kv("time_step", "rayleigh_fraction", num(d.uniform(0.05, 0.4)));
  header("[container]");
  kv("container", "diameter_m", num(diameter * d.uniform(12.0, 30.0)));
  kv("container", "height_m", num(diameter * 40.0));
  kv("container", "lid", d.integer(0, 1) ? "true" : "false");
  header("[particles]");
  kv("particles", "count", std::to_string(d.integer(5, 40)));
  header("[particles.psd]");
  if (d.integer(0, 1)) {
    kv("particles.psd", "kind", "\"mono\"");
    kv("particles.psd", "diameter_m", num(diameter));
  } else {
    kv("particles.psd", "kind", "\"gaussian\"");
    kv("particles.psd", "mean_m", num(diameter));
    kv("particles.psd", "std_m", num(diameter * d.uniform(0.0, 0.2)));
  }
  header("[insertion]");
  kv("insertion", "method", "\"random\"");
  kv("insertion", "seed", std::to_string(d.integer(0, 1 << 30)));
  kv("insertion", "solid_fraction", num(d.uniform(0.02, 0.2)));
  header("[[stages]]");
  kv("stages", "kind", "\"settle\"");
  kv("stages", "max_time_s", "1e-3");
  return t;
}

TEST(StressSceneFuzz, ThousandsOfRandomValidScenesRunOrStopClearly) {
  Draw d{std::mt19937_64(20261214)};
  int ran = 0, unstable = 0, rejected = 0;
  std::map<std::string, int> reasons;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    double diameter = 0.0;
    const SceneText t = random_scene(d, diameter);
    const std::string text = t.str();
    try {
      const SceneSpec scene = parse_scene(text, "fuzz.toml", ".");
      BuiltScene built = build_scene(scene);
      EngineConfig cfg = built.config;
      // Shake the container in three axes up to Gamma = 10 at 20-200 Hz, ramped in (Eq. 15-16
      // with the C1 ramp: the walls start where the particles were inserted, at rest).
      const double f = d.uniform(20.0, 200.0);
      const double amp = d.uniform(0.0, 10.0) * 9.81 / std::pow(2.0 * std::numbers::pi * f, 2);
      for (int a = 0; a < 3; ++a) {
        cfg.motion.axes[static_cast<std::size_t>(a)] = SineMotion{amp, f, d.uniform(0.0, 6.28), 0.0, 1.0 / f};
      }
      Simulation sim(cfg, std::move(built.particles));
      sim.step(300);
      bool finite = true;
      for (const auto& x : sim.particles().positions()) finite = finite && std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
      ASSERT_TRUE(finite) << "scene " << k << " ran to a non-finite state:\n" << text;
      ASSERT_EQ(sim.particles_lost(), 0u) << "scene " << k << ":\n" << text;
      ++ran;
    } catch (const InstabilityError& e) {
      ASSERT_NE(std::string(e.what()).find("suggested time step"), std::string::npos) << e.what();
      ++unstable;
      ++reasons["unstable: " + std::string(e.what()).substr(0, 40)];
      if (unstable <= 2) std::cout << e.what() << "\n" << text << "\n";
    } catch (const InputError& e) {
      ASSERT_FALSE(std::string(e.what()).empty());
      ++rejected;
      ++reasons[std::string(e.what()).substr(0, 60)];
    }
  }
  for (const auto& [why, count] : reasons) std::cout << "  rejected " << count << "x: " << why << "\n";
  std::cout << "fuzzed scenes: " << n << " (ran " << ran << ", stopped unstable " << unstable << ", rejected "
            << rejected << ")\n";
  RecordProperty("ran", ran);
  RecordProperty("unstable", unstable);
  RecordProperty("rejected", rejected);
  EXPECT_GT(ran, n * 8 / 10) << "the fuzzer should mostly draw scenes that run";
}

TEST(StressSceneFuzz, RandomInvalidScenesAreRejectedNamingTheKey) {
  struct Mutation {
    const char* key;
    const char* value;
  };
  const Mutation mutations[] = {
      {"materials.youngs_modulus_pa", "-5e7"},   {"materials.youngs_modulus_pa", "0"},
      {"materials.poisson_ratio", "0.7"},        {"materials.restitution", "0"},
      {"materials.restitution", "1.5"},          {"materials.friction", "-0.1"},
      {"materials.rolling_friction", "-1"},      {"materials.density_kg_m3", "-7980"},
      {"materials.surface_energy_j_m2", "-0.1"}, {"contact.normal", "\"hertzz\""},
      {"contact.adhesion", "\"glue\""},          {"time_step.rayleigh_fraction", "3"},
      {"container.diameter_m", "0"},             {"container.height_m", "-1"},
      {"particles.count", "0"},                  {"particles.psd.kind", "\"cubic\""},
      {"insertion.method", "\"teleport\""},      {"insertion.solid_fraction", "0.9"},
      {"stages.kind", "\"shake\""},              {"stages.max_time_s", "-1"},
  };
  Draw d{std::mt19937_64(7)};
  int checked = 0;
  for (int k = 0; k < 1000; ++k) {
    double diameter = 0.0;
    SceneText t = random_scene(d, diameter);
    const Mutation& m = d.pick(mutations);
    bool present = false;
    for (const auto& [key, line] : t.lines) present = present || key == m.key;
    if (!present) continue;  // e.g. the psd keys of the other kind
    t.set(m.key, m.value);
    const std::string text = t.str();
    const std::string leaf = std::string(m.key).substr(std::string(m.key).rfind('.') + 1);
    try {
      const SceneSpec scene = parse_scene(text, "fuzz.toml", ".");
      BuiltScene built = build_scene(scene);
      Simulation sim(built.config, std::move(built.particles));
      ADD_FAILURE() << "accepted " << m.key << " = " << m.value << ":\n" << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(leaf), std::string::npos)
          << "the error for " << m.key << " = " << m.value << " does not name '" << leaf << "': " << e.what();
      ++checked;
    }
  }
  EXPECT_GT(checked, 900);
  RecordProperty("invalid_scenes_rejected", checked);
}

}  // namespace
}  // namespace rigtwin::sim
