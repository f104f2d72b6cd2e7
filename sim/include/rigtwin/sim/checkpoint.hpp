#pragma once
// Versioned binary checkpoint of a run, so a settled bed is reused by many vibration runs and a
// restarted run continues bit-for-bit. Layout (all little-endian IEEE-754, checked on read):
//   magic "RIGTWCKP" (8 bytes), u32 version, u32 endianness marker 0x01020304,
//   f64 1.0 (floating-point format check), u64 particle count, f64 time_s, i64 step,
//   f64 dt_s, f64 time_origin_s, i64 step_origin (version 2), string scene name, string stage
//   name, string rng state,
//   per particle (in the engine's current order): i64 id, u32 type, f64 radius, f64 mass,
//     3 x f64 position, velocity, angular velocity, force, torque,
//   u64 contact count, per contact: i64 id_i, i64 id_j, i32 wall, 3 x f64 tangential,
//     3 x f64 rolling, u8 adhesive, f64 sqrt of the JKR contact radius (version 3),
//   u64 FNV-1a checksum of everything before it.
// Strings are u64 length + bytes. A reader rejects a wrong magic, version, byte order, checksum
// or truncated file with InputError(path, what). Version 1 files (without the time origin) are
// still read; their origin is taken as (time_s, step). Version 1 and 2 files have no JKR radius:
// their bonded contacts restart the contact radius' Newton cold (the same force to 1e-15).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/particles.hpp"
#include "rigtwin/sim/simulation.hpp"

namespace rigtwin::sim {

inline constexpr std::uint32_t cCheckpointVersion = 3;

struct Checkpoint {
  double time_s = 0.0;
  std::int64_t step = 0;
  double dt_s = 0.0;
  /// The run's clock: t = time_origin_s + (step - step_origin) dt. Kept so that a restart
  /// computes the same t bit for bit (moving walls follow D(t)), rather than t + k dt.
  double time_origin_s = 0.0;
  std::int64_t step_origin = 0;
  std::string scene_name;
  std::string stage_name;   ///< the stage that had just finished (or was running)
  std::string rng_state;    ///< textual std::mt19937_64 state, when the run uses one
  ParticleStore particles;  ///< with forces and torques of the last force evaluation
  std::vector<ContactRecord> contacts;
};

/// Snapshot of a running simulation.
[[nodiscard]] Checkpoint make_checkpoint(const Simulation& sim, std::string scene_name, std::string stage_name);
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& ckpt);  ///< atomic
[[nodiscard]] Checkpoint read_checkpoint(const std::filesystem::path& path);

/// A Simulation that continues the checkpointed run bit-for-bit with `config` (which must be
/// the configuration of the original run, or a new stage's when continuing with another motion).
/// With `positions_only` the velocities, spins and contact history are zeroed and the forces
/// recomputed (the peer S2 start).
[[nodiscard]] Simulation resume(const Checkpoint& ckpt, EngineConfig config, bool positions_only = false);

/// A copy of a particle store whose masses are bit-identical to `src` (ParticleStore::add derives
/// the mass from radius and density, so the density is adjusted by ulps until it reproduces the
/// stored mass exactly).
[[nodiscard]] ParticleStore copy_particles_exact(std::span<const std::int64_t> ids, std::span<const std::uint32_t> types,
                                                 std::span<const double> radii, std::span<const double> masses,
                                                 std::span<const Vec3> pos, std::span<const Vec3> vel,
                                                 std::span<const Vec3> omega, std::span<const Vec3> force,
                                                 std::span<const Vec3> torque);

}  // namespace rigtwin::sim
