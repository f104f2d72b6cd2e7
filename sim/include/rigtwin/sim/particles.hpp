#pragma once
// Particle store: structure of arrays with a hot/cold split (Box2D v3 style). The arrays the
// integrator and the contact loop touch every step (position, velocity, angular velocity, force,
// torque) are separate and contiguous; per-particle constants (radius, mass and their inverses,
// type, persistent id) live in their own arrays. Indices change when the engine reorders the
// particles spatially; the persistent id never does.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// Everything that defines one sphere when it is added.
struct ParticleInit {
  std::int64_t id = -1;     ///< persistent id; -1: the store assigns the next free one
  std::uint32_t type = 0;   ///< material / particle type index into EngineConfig::materials
  double radius_m = 0.0;
  double density_kg_m3 = 0.0;
  Vec3 position_m{};
  Vec3 velocity_m_s{};
  Vec3 angular_velocity_rad_s{};
};

class ParticleStore {
 public:
  ParticleStore() = default;

  void reserve(std::size_t inN);
  /// Adds a solid sphere (mass 4/3 pi r^3 rho, inertia 2/5 m r^2). Throws rigtwin::InputError for
  /// a non-positive radius or density. Returns its index. (Duplicate ids are
  /// rejected when a Simulation is built from the store.)
  std::size_t add(const ParticleInit& inP);
  [[nodiscard]] std::size_t size() const noexcept { return mPos.size(); }
  [[nodiscard]] bool empty() const noexcept { return mPos.empty(); }

  // Hot arrays (SI): m, m/s, rad/s, N, N m.
  [[nodiscard]] std::span<Vec3> positions() noexcept { return mPos; }
  [[nodiscard]] std::span<const Vec3> positions() const noexcept { return mPos; }
  [[nodiscard]] std::span<Vec3> velocities() noexcept { return mVel; }
  [[nodiscard]] std::span<const Vec3> velocities() const noexcept { return mVel; }
  [[nodiscard]] std::span<Vec3> angular_velocities() noexcept { return mOmega; }
  [[nodiscard]] std::span<const Vec3> angular_velocities() const noexcept { return mOmega; }
  /// Force and torque of the last force evaluation. A checkpoint must keep them: velocity Verlet
  /// starts each step with a half kick from them, so a bit-for-bit restart needs them.
  [[nodiscard]] std::span<Vec3> forces() noexcept { return mForce; }
  [[nodiscard]] std::span<const Vec3> forces() const noexcept { return mForce; }
  [[nodiscard]] std::span<Vec3> torques() noexcept { return mTorque; }
  [[nodiscard]] std::span<const Vec3> torques() const noexcept { return mTorque; }

  // Cold arrays.
  [[nodiscard]] std::span<const double> radii() const noexcept { return mRadius; }
  [[nodiscard]] std::span<const double> masses() const noexcept { return mMass; }
  [[nodiscard]] std::span<const double> inverse_masses() const noexcept { return mInvMass; }
  [[nodiscard]] std::span<const double> inverse_inertias() const noexcept { return mInvInertia; }
  [[nodiscard]] std::span<const std::uint32_t> types() const noexcept { return mType; }
  [[nodiscard]] std::span<const std::int64_t> ids() const noexcept { return mId; }
  [[nodiscard]] double density(std::size_t inI) const noexcept;  ///< kg/m^3, from mass and radius

  /// Reorders every array so that new index k holds old index inOrder[k] (a permutation).
  void permute(std::span<const std::uint32_t> inOrder);

  [[nodiscard]] double min_radius() const noexcept;
  [[nodiscard]] double max_radius() const noexcept;
  [[nodiscard]] double total_mass() const noexcept;
  /// Heap bytes held by the arrays (capacity, not size).
  [[nodiscard]] std::size_t memory_bytes() const noexcept;

 private:
  std::vector<Vec3> mPos, mVel, mOmega, mForce, mTorque;
  std::vector<double> mRadius, mMass, mInvMass, mInvInertia;
  std::vector<std::uint32_t> mType;
  std::vector<std::int64_t> mId;
  std::int64_t mNextId = 1;
};

}  // namespace rigtwin::sim
