#pragma once
// Uniform cell grid and Verlet half list (private to the engine). Cells are at least one
// interaction cut-off wide, so every partner of a particle lies in the 27 cells around it.
// Positions outside the grid's box are clamped into the edge cells, which stays correct (a
// clamped particle's partners are clamped too or lie in the edge cells).
#include <cstdint>
#include <span>
#include <vector>

#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim::detail {

struct Box {
  Vec3 lo{-1e300, -1e300, -1e300};
  Vec3 hi{1e300, 1e300, 1e300};
};

class CellGrid {
 public:
  /// Bins the positions. The box is the particles' bounding box intersected with inLimit; the
  /// cell edge is at least inMinCell and grows if the grid would exceed ~2 cells per particle.
  void build(std::span<const Vec3> inPos, double inMinCell, const Box& inLimit, int inThreads);
  /// Particles sorted by cell (z-major, then y, then x), stable in index: a spatial order.
  [[nodiscard]] std::span<const std::uint32_t> sorted_particles() const noexcept { return mItems; }
  [[nodiscard]] std::size_t memory_bytes() const noexcept;

  /// Half list: for each i, the j > i with |r_j - r_i| < R_i + R_j + inExtra, ascending in j.
  /// CSR in ioOffsets (size N+1) and ioNbr. Identical whatever the thread count.
  void half_list(std::span<const Vec3> inPos, std::span<const double> inRadius, double inExtra, int inThreads,
                 std::vector<std::uint32_t>& ioOffsets, std::vector<std::uint32_t>& ioNbr) const;

 private:
  [[nodiscard]] int coord(double inX, double inLo, int inN) const noexcept;
  Vec3 mOrigin{};
  double mCell = 1.0;
  int mNx = 1, mNy = 1, mNz = 1;
  std::vector<std::uint32_t> mStart;   // per cell, size ncell + 1
  std::vector<std::uint32_t> mItems;   // particle indices sorted by cell
  std::vector<std::uint32_t> mCellOf;  // per particle
};

}  // namespace rigtwin::sim::detail
