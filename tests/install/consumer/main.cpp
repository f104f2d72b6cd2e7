// Links the installed rigtwin::sim and runs the installed Hertz collision scene
// (share/rigtwin/examples/scenes/hertz_collision.toml: two equal elastic spheres head on, no
// gravity, e = 1; Chung & Ooi 2011 test 1). Elastic: the kinetic energy after the collision
// equals the one before, 2 * m v^2 / 2 with m = rho pi d^3 / 6, to 1e-3. Exit 0 when it does.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer hertz_collision.toml\n");
    return 2;
  }
  const rigtwin::sim::SceneSpec scene = rigtwin::sim::load_scene(argv[1]);
  const rigtwin::sim::RunReport report = rigtwin::sim::run_scene(scene, {});
  const double d = 300e-6, rho = 7980.0, v = 0.5;
  const double m = rho * std::numbers::pi * d * d * d / 6.0;
  const double ke0 = 2.0 * 0.5 * m * v * v;
  const double ratio = report.kinetic_energy_j / ke0;
  std::printf("particles %zu, steps %lld, KE after / before = %.6f\n", report.particles,
              static_cast<long long>(report.steps), ratio);
  return report.particles == 2 && std::abs(ratio - 1.0) < 1e-3 ? 0 : 1;
}
