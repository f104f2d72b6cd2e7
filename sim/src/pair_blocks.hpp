#pragma once
// The thread blocks of the pair loop and their slots (private; see pair_kernel.hpp "Threads").
// At each rebuild the particles (in spatial order) are cut into one block of contiguous indices
// per thread, of about equal work. A list pair (i, j) whose j lies in a later block is a slot
// pair: its owner thread evaluates it first (phase A) into its slot, and j's block adds the slot
// when it starts j's force (phase B). None of this depends on the contact law, so the partition
// is computed once per rebuild by compiled code (pair_blocks.cpp); the per-particle accessors the
// pair loop calls are inline.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rigtwin/sim/contact/geometry.hpp"  // RIGTWIN_FORCE_INLINE
#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim::detail {

/// A slot pair's result: the force on i and the torques on i and j.
struct SlotResult {
  Vec3 f, ti, tj;
};

class PairBlocks {
 public:
  /// Cuts [0, n) into one block per thread of about equal work (list pairs + 2 per particle)
  /// and indexes the slot pairs that cross into later blocks. inOffsets/inNbr: the half list
  /// (CSR, partners of each i ascending).
  void build(std::span<const std::uint32_t> inOffsets, std::span<const std::uint32_t> inNbr, std::size_t inN,
             int inThreads);

  [[nodiscard]] std::size_t blocks() const noexcept { return mBlockBegin.size() > 1 ? mBlockBegin.size() - 1 : 0; }
  [[nodiscard]] std::size_t begin(std::size_t inB) const noexcept { return mBlockBegin[inB]; }
  [[nodiscard]] std::size_t end(std::size_t inB) const noexcept { return mBlockBegin[inB + 1]; }
  /// Particle i's list entries [offsets[i], split) lie in its block, [split, offsets[i + 1]) are
  /// its slot pairs.
  [[nodiscard]] std::uint32_t split_of(std::span<const std::uint32_t> inOffsets, std::size_t inI) const noexcept {
    return inOffsets[inI + 1] - (mSlotStart[inI + 1] - mSlotStart[inI]);
  }
  /// The slot of i's list entry k >= split_of(i).
  [[nodiscard]] std::uint32_t slot_of(std::size_t inI, std::uint32_t inK, std::uint32_t inSplit) const noexcept {
    return mSlotStart[inI] + (inK - inSplit);
  }
  [[nodiscard]] bool has_slots(std::size_t inI) const noexcept { return mSlotStart[inI + 1] != mSlotStart[inI]; }

  /// Phase A's output for a slot: the pair acted, with this result (set), or not (clear).
  void set(std::uint32_t inSlot, const SlotResult& inR) noexcept {
    mSlotActive[inSlot] = 1;
    mSlot[inSlot] = inR;
  }
  void clear(std::uint32_t inSlot) noexcept { mSlotActive[inSlot] = 0; }
  /// Marks every slot of particles [inLo, inHi) inactive (the batched phase A sets only the active).
  void clear_slots(std::size_t inLo, std::size_t inHi) noexcept;

  /// Phase B's start for particles [inLo, inHi): F = m g minus the slots other blocks evaluated
  /// for pairs (k, i), T their torques on j, in ascending k (the canonical order).
  void start_forces(std::size_t inLo, std::size_t inHi, std::span<const double> inMass, const Vec3& inGravity,
                    std::span<Vec3> outForce, std::span<Vec3> outTorque) const noexcept;

  /// i's own slots to later blocks: they have the largest j, so they come after its other pairs.
  RIGTWIN_FORCE_INLINE void add_own_slots(std::size_t inI, Vec3& ioF, Vec3& ioT) const noexcept {
    for (std::uint32_t slot = mSlotStart[inI]; slot < mSlotStart[inI + 1]; ++slot) {
      if (!mSlotActive[slot]) continue;
      ioF += mSlot[slot].f;
      ioT += mSlot[slot].ti;
    }
  }

  [[nodiscard]] std::size_t memory_bytes() const noexcept;

 private:
  std::vector<std::size_t> mBlockBegin;            // nblocks + 1
  std::vector<std::uint32_t> mSlotStart;           // per particle, n + 1
  std::vector<std::uint32_t> mRevStart, mRevSlot;  // slots by their j, ascending i (CSR)
  std::vector<SlotResult> mSlot;
  std::vector<std::uint8_t> mSlotActive;
};

}  // namespace rigtwin::sim::detail
