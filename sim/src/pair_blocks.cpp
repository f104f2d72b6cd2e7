// The thread blocks and slots of the pair loop (pair_blocks.hpp): built once per rebuild,
// the same for every contact law, so compiled once instead of once per law composition.
#include "pair_blocks.hpp"

#include <algorithm>

namespace rigtwin::sim::detail {

void PairBlocks::build(std::span<const std::uint32_t> inOffsets, std::span<const std::uint32_t> inNbr, std::size_t inN,
                       int inThreads) {
  const std::size_t nb = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(inThreads, 1)),
                                                                        std::max<std::size_t>(inN, 1)));
  mBlockBegin.assign(nb + 1, 0);
  mBlockBegin[nb] = inN;
  const auto work = [&](std::size_t i) { return static_cast<std::size_t>(inOffsets[i]) + 2 * i; };
  const std::size_t total = inN > 0 ? work(inN) : 0;
  for (std::size_t b = 1; b < nb; ++b) {
    std::size_t lo = mBlockBegin[b - 1], hi = inN;
    const std::size_t target = total * b / nb;
    while (lo < hi) {  // first i with work(i) >= target
      const std::size_t mid = lo + (hi - lo) / 2;
      if (work(mid) < target) lo = mid + 1; else hi = mid;
    }
    mBlockBegin[b] = lo;
  }
  mSlotStart.assign(inN + 1, 0);
  mRevStart.assign(inN + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto end = static_cast<std::uint32_t>(mBlockBegin[b + 1]);
    for (std::size_t i = mBlockBegin[b]; i < mBlockBegin[b + 1]; ++i) {
      const auto first = inNbr.begin() + inOffsets[i], last = inNbr.begin() + inOffsets[i + 1];
      const auto split = std::lower_bound(first, last, end);
      mSlotStart[i + 1] = mSlotStart[i] + static_cast<std::uint32_t>(last - split);
      for (auto it = split; it != last; ++it) ++mRevStart[*it + 1];
    }
  }
  for (std::size_t i = 0; i < inN; ++i) mRevStart[i + 1] += mRevStart[i];
  const std::size_t nslots = mSlotStart[inN];
  // The slot arrays follow the boundary layer: while a bed falls through its spatial order the
  // layer is wide, once settled it is a particle layer or two, so do not keep a high-water mark.
  if (mSlot.capacity() > 2 * nslots + 1024) {
    std::vector<SlotResult>().swap(mSlot);
    std::vector<std::uint8_t>().swap(mSlotActive);
    std::vector<std::uint32_t>().swap(mRevSlot);
  }
  mSlot.resize(nslots);
  mSlotActive.assign(nslots, 0);
  mRevSlot.resize(nslots);
  std::vector<std::uint32_t> fill(mRevStart.begin(), mRevStart.end() - 1);
  for (std::size_t i = 0; i < inN; ++i) {
    const std::uint32_t split = split_of(inOffsets, i);
    for (std::uint32_t k = split; k < inOffsets[i + 1]; ++k) mRevSlot[fill[inNbr[k]]++] = slot_of(i, k, split);
  }
}

void PairBlocks::clear_slots(std::size_t inLo, std::size_t inHi) noexcept {
  std::fill(mSlotActive.begin() + mSlotStart[inLo], mSlotActive.begin() + mSlotStart[inHi], std::uint8_t{0});
}

void PairBlocks::start_forces(std::size_t inLo, std::size_t inHi, std::span<const double> inMass, const Vec3& inGravity,
                              std::span<Vec3> outForce, std::span<Vec3> outTorque) const noexcept {
  for (std::size_t i = inLo; i < inHi; ++i) {
    Vec3 fi = inMass[i] * inGravity, ti{};
    for (std::uint32_t r = mRevStart[i]; r < mRevStart[i + 1]; ++r) {
      const std::uint32_t slot = mRevSlot[r];
      if (!mSlotActive[slot]) continue;
      fi -= mSlot[slot].f;
      ti += mSlot[slot].tj;
    }
    outForce[i] = fi;
    outTorque[i] = ti;
  }
}

std::size_t PairBlocks::memory_bytes() const noexcept {
  return (mSlotStart.capacity() + mRevStart.capacity() + mRevSlot.capacity()) * sizeof(std::uint32_t) +
         mSlot.capacity() * sizeof(SlotResult) + mSlotActive.capacity() + mBlockBegin.capacity() * sizeof(std::size_t);
}

}  // namespace rigtwin::sim::detail
