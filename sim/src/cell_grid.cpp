// Cell grid and Verlet half list (cell_grid.hpp).
#include "cell_grid.hpp"

#include <algorithm>
#include <cmath>

#include <omp.h>

namespace rigtwin::sim::detail {

int CellGrid::coord(double inX, double inLo, int inN) const noexcept {
  const double c = std::floor((inX - inLo) / mCell);
  if (!(c >= 0.0)) return 0;  // also NaN
  return c >= static_cast<double>(inN - 1) ? inN - 1 : static_cast<int>(c);
}

void CellGrid::build(std::span<const Vec3> inPos, double inMinCell, const Box& inLimit, int inThreads) {
  const std::size_t n = inPos.size();
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : inPos) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  if (n == 0) lo = hi = {};
  lo = {std::clamp(lo.x, inLimit.lo.x, inLimit.hi.x), std::clamp(lo.y, inLimit.lo.y, inLimit.hi.y),
        std::clamp(lo.z, inLimit.lo.z, inLimit.hi.z)};
  hi = {std::clamp(hi.x, lo.x, inLimit.hi.x), std::clamp(hi.y, lo.y, inLimit.hi.y), std::clamp(hi.z, lo.z, inLimit.hi.z)};
  mOrigin = lo;
  mCell = inMinCell;
  const double max_cells = 2.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    const double nx = std::floor((hi.x - lo.x) / mCell) + 1.0, ny = std::floor((hi.y - lo.y) / mCell) + 1.0,
                 nz = std::floor((hi.z - lo.z) / mCell) + 1.0;
    if (nx * ny * nz <= max_cells) {
      mNx = static_cast<int>(nx);
      mNy = static_cast<int>(ny);
      mNz = static_cast<int>(nz);
      break;
    }
    mCell *= 1.25;
  }
  const std::size_t ncell = static_cast<std::size_t>(mNx) * static_cast<std::size_t>(mNy) * static_cast<std::size_t>(mNz);
  mCellOf.resize(n);
#pragma omp parallel for num_threads(inThreads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = inPos[i];
    const int cx = coord(p.x, mOrigin.x, mNx), cy = coord(p.y, mOrigin.y, mNy), cz = coord(p.z, mOrigin.z, mNz);
    mCellOf[i] = static_cast<std::uint32_t>((cz * mNy + cy) * mNx + cx);
  }
  mStart.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++mStart[mCellOf[i] + 1];
  for (std::size_t c = 0; c < ncell; ++c) mStart[c + 1] += mStart[c];
  mItems.resize(n);
  std::vector<std::uint32_t> fill(mStart.begin(), mStart.end() - 1);
  for (std::size_t i = 0; i < n; ++i) mItems[fill[mCellOf[i]]++] = static_cast<std::uint32_t>(i);
}

void CellGrid::half_list(std::span<const Vec3> inPos, std::span<const double> inRadius, double inExtra, int inThreads,
                         std::vector<std::uint32_t>& ioOffsets, std::vector<std::uint32_t>& ioNbr) const {
  const std::size_t n = inPos.size();
  ioOffsets.assign(n + 1, 0);
  const int nthreads = std::max(1, inThreads);
  std::vector<std::vector<std::uint32_t>> local(static_cast<std::size_t>(nthreads));
#pragma omp parallel num_threads(nthreads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    std::vector<std::uint32_t>& out = local[t];
    out.clear();
    out.reserve((end - begin) * 8);
    std::vector<std::uint32_t> mine;
    for (std::size_t i = begin; i < end; ++i) {
      mine.clear();
      const Vec3 pi = inPos[i];
      const double ri = inRadius[i] + inExtra;
      const std::uint32_t c = mCellOf[i];
      const int cx = static_cast<int>(c % static_cast<std::uint32_t>(mNx));
      const int cy = static_cast<int>((c / static_cast<std::uint32_t>(mNx)) % static_cast<std::uint32_t>(mNy));
      const int cz = static_cast<int>(c / static_cast<std::uint32_t>(mNx * mNy));
      for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, mNz - 1); ++z) {
        for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, mNy - 1); ++y) {
          const int row = (z * mNy + y) * mNx;
          const std::uint32_t b = mStart[static_cast<std::size_t>(row + std::max(cx - 1, 0))];
          const std::uint32_t e = mStart[static_cast<std::size_t>(row + std::min(cx + 1, mNx - 1)) + 1];
          for (std::uint32_t k = b; k < e; ++k) {
            const std::uint32_t j = mItems[k];
            if (j <= i) continue;
            const Vec3 d = inPos[j] - pi;
            const double cut = ri + inRadius[j];
            if (norm2(d) < cut * cut) mine.push_back(j);
          }
        }
      }
      std::sort(mine.begin(), mine.end());
      ioOffsets[i + 1] = static_cast<std::uint32_t>(mine.size());
      out.insert(out.end(), mine.begin(), mine.end());
    }
  }
  for (std::size_t i = 0; i < n; ++i) ioOffsets[i + 1] += ioOffsets[i];
  ioNbr.resize(ioOffsets[n]);
  std::size_t pos = 0;
  for (const auto& l : local) {
    std::copy(l.begin(), l.end(), ioNbr.begin() + static_cast<std::ptrdiff_t>(pos));
    pos += l.size();
  }
}

std::size_t CellGrid::memory_bytes() const noexcept {
  return (mStart.capacity() + mItems.capacity() + mCellOf.capacity()) * sizeof(std::uint32_t);
}

}  // namespace rigtwin::sim::detail
