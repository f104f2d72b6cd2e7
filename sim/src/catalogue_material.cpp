// See catalogue_material.hpp.
#include "rigtwin/sim/catalogue_material.hpp"

#include <string>

namespace rigtwin::sim {

MaterialProps catalogue_material(const model::Material& c) {
  MaterialProps m;
  m.name = std::string(c.name);
  m.density_kg_m3 = c.density_kg_m3;
  m.youngs_modulus_pa = c.youngs_modulus_pa;
  m.poisson_ratio = c.poisson_ratio;
  m.surface_energy_j_m2 = c.surface_energy_j_m2;
  m.friction = c.friction;
  m.rolling_friction = c.rolling_friction;
  m.restitution = c.restitution;
  return m;
}

}  // namespace rigtwin::sim
