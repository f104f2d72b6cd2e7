#pragma once
// The DEM engine. Built once from a configuration and a particle store; the contact-model choice
// is mapped here, once, to one compiled force kernel (see contact/composed.hpp), so the inner loop
// has no virtual calls and no per-pair switches.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/contact_record.hpp"
#include "rigtwin/sim/particles.hpp"

namespace rigtwin::sim {

/// Thrown when a run turns unstable (NaN, overlap beyond the limit, energy runaway): names the step
/// and a time step that should be stable, instead of returning silent garbage.
class InstabilityError : public std::runtime_error {
 public:
  InstabilityError(const std::string& inWhat, std::int64_t inStep, double inSuggestedDt_s)
      : std::runtime_error(inWhat), mStep(inStep), mSuggestedDt(inSuggestedDt_s) {}
  [[nodiscard]] std::int64_t step() const noexcept { return mStep; }
  [[nodiscard]] double suggested_dt_s() const noexcept { return mSuggestedDt; }

 private:
  std::int64_t mStep;
  double mSuggestedDt;
};

/// One physics term and whether the compiled kernel includes it.
struct PhysicsTerm {
  std::string name;    ///< e.g. "normal", "adhesion"
  std::string model;   ///< e.g. "hertz_mindlin_restitution", "none"
  bool active = false;
  std::string reason;  ///< why active / skipped (e.g. the Bond number)
};

struct KineticEnergy {
  double translational_j = 0.0;
  double rotational_j = 0.0;
  [[nodiscard]] double total_j() const noexcept { return translational_j + rotational_j; }
};

/// Where a moving wall is now.
struct WallState {
  WallSpec spec;          ///< as configured (point at t = 0)
  Vec3 displacement_m{};  ///< current rigid displacement
  Vec3 velocity_m_s{};
};

class KernelBase;  // the compiled force kernel (private)

class Simulation {
 public:
  /// Validates the configuration (throws rigtwin::InputError naming the field) and chooses dt.
  /// If `inForcesValid`, the store's force/torque arrays are taken as F(t) (a restart); otherwise
  /// they are computed at construction.
  Simulation(EngineConfig inConfig, ParticleStore inParticles, bool inForcesValid = false);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  /// Advances n steps of velocity Verlet (Eq. 9-10). Throws InstabilityError.
  void step(std::int64_t inSteps);

  /// Restart: time, step counter and the contact history of a checkpoint. Call before step().
  void restore(double inTime_s, std::int64_t inStep, const std::vector<ContactRecord>& inContacts);
  /// The same with the original run's clock origin (t = origin + (step - step_origin) dt), so
  /// that the restarted run computes t, and so the wall positions D(t), bit for bit.
  void restore(double inTime_s, std::int64_t inStep, const std::vector<ContactRecord>& inContacts,
               double inTimeOrigin_s, std::int64_t inStepOrigin);

  [[nodiscard]] double time_s() const noexcept;
  [[nodiscard]] std::int64_t step_count() const noexcept;
  [[nodiscard]] double dt_s() const noexcept;
  /// The clock: time_s() = time_origin_s() + (step_count() - step_origin()) dt_s().
  [[nodiscard]] double time_origin_s() const noexcept;
  [[nodiscard]] std::int64_t step_origin() const noexcept;
  /// How dt was chosen: "fixed ..." or "auto: 0.2 t_R = ... (Rayleigh limit) < t_H/30 = ...".
  [[nodiscard]] const std::string& dt_reason() const noexcept;

  [[nodiscard]] KineticEnergy kinetic_energy() const;
  /// Largest overlap / smaller radius at the last force evaluation (particle pairs and walls).
  [[nodiscard]] double max_overlap_ratio() const noexcept;
  /// Largest overlap / smaller radius over every force evaluation since construction (the
  /// transient peak of an impact, which the last step's value does not show).
  [[nodiscard]] double peak_overlap_ratio() const noexcept;
  /// Contacts (overlap > 0 or adhesive) at the last force evaluation: particle pairs, walls.
  [[nodiscard]] std::size_t contact_count() const noexcept;
  [[nodiscard]] std::size_t wall_contact_count() const noexcept;
  /// Particles outside the container (beyond the side wall or below the floor by a radius).
  [[nodiscard]] std::size_t particles_lost() const;
  [[nodiscard]] const std::vector<PhysicsTerm>& physics_terms() const noexcept;

  [[nodiscard]] const ParticleStore& particles() const noexcept;
  [[nodiscard]] const EngineConfig& config() const noexcept;
  [[nodiscard]] std::vector<WallState> walls() const;
  /// All live contacts with their history (for checkpoints), in a canonical order (by ids).
  [[nodiscard]] std::vector<ContactRecord> contacts() const;
  [[nodiscard]] int threads() const noexcept;
  /// Heap bytes: particles + neighbour lists + contact history + cell grid + buffers.
  [[nodiscard]] std::size_t memory_bytes() const;
  /// Neighbour-list rebuilds so far.
  [[nodiscard]] std::int64_t rebuild_count() const noexcept;

  /// Zeroes velocities and angular velocities (and keeps positions), e.g. for S2 starting from a
  /// settled bed.
  void zero_velocities();

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace rigtwin::sim
