#pragma once
// One contact's history as a checkpoint stores it (checkpoint.hpp writes these fields, in this
// order, whatever law is compiled). Its own header so that each contact law's State can save
// and load its part (State::save / State::load in contact/*.hpp) without the engine's headers.
#include <cstdint>

#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// Per-contact state for checkpoints. Walls: wall >= 0 and id_j = -1. A field no compiled law
/// has stays at its zero value, and a law ignores the fields of the others.
struct ContactRecord {
  std::int64_t id_i = -1;
  std::int64_t id_j = -1;
  std::int32_t wall = -1;
  Vec3 tangential_m{};       ///< tangential spring displacement (m)
  Vec3 rolling_n_m{};        ///< EPSD rolling spring torque (N m)
  std::uint8_t adhesive = 0; ///< JKR contact alive (hysteresis state)
  double jkr_sqrt_radius_m05 = 0.0;  ///< sqrt of the JKR contact radius at the last step (version 3)
};

}  // namespace rigtwin::sim
