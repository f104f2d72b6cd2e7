#pragma once
// The force kernel interface (private). One virtual call per step, never per pair: the
// implementation, PairKernel<Law> (pair_kernel.hpp), is compiled once per contact-law composition.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "contact_geometry.hpp"
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/particles.hpp"
#include "rigtwin/sim/contact_record.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::detail {

struct ForceStats {
  double max_overlap_ratio = 0.0;
  std::size_t pair_contacts = 0;
  std::size_t wall_contacts = 0;
};

/// Material tables the kernel builds its law parameters from (ntypes^2 pair entries, row-major,
/// and ntypes * nwallmaterials wall entries).
struct MaterialTables {
  std::size_t types = 0;
  std::size_t wall_materials = 0;
  std::vector<contact::PairMaterial> pair;
  std::vector<contact::PairMaterial> wall;
};

class KernelBase {
 public:
  virtual ~KernelBase() = default;
  /// Largest gap beyond touching at which the law still acts (adhesion), for the list cut-off.
  [[nodiscard]] virtual double interaction_range(double inMaxReff) const = 0;
  /// Rebuilds the neighbour and wall lists, carrying live contact history over.
  virtual void rebuild(const ParticleStore& inP, std::span<const WallRuntime> inWalls, double inSkin, int inThreads) = 0;
  /// The particles were re-sorted: new index k holds old index inOrder[k].
  virtual void permute(std::span<const std::uint32_t> inOrder) = 0;
  /// F = m g + contacts, T = contacts. Deterministic: the same bits for any thread count.
  virtual ForceStats compute(ParticleStore& ioP, std::span<const WallRuntime> inWalls, const Vec3& inGravity,
                             double inDt, int inThreads) = 0;
  [[nodiscard]] virtual std::vector<ContactRecord> contacts(const ParticleStore& inP) const = 0;
  /// Takes a checkpoint's history; it is merged at the next rebuild.
  virtual void restore(const ParticleStore& inP, const std::vector<ContactRecord>& inRecords) = 0;
  [[nodiscard]] virtual std::size_t memory_bytes() const = 0;
};

/// The one place where the run-time choice becomes a compiled kernel (kernel_factory.cpp).
[[nodiscard]] std::unique_ptr<KernelBase> make_kernel(NormalModel inNormal, TangentialModel inTangential,
                                                      RollingModel inRolling, AdhesionModel inAdhesion,
                                                      const MaterialTables& inTables);

}  // namespace rigtwin::sim::detail
