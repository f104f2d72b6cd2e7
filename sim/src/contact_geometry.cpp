// The wall lists and the container's box for the cell grid (contact_geometry.hpp): once per
// rebuild, law-independent.
#include "contact_geometry.hpp"

#include <algorithm>
#include <utility>

namespace rigtwin::sim::detail {

void particles_near_wall(const WallRuntime& inW, std::span<const Vec3> inPos, std::span<const double> inRadius, double inExtra,
                         std::vector<std::uint32_t>& outList) {
  outList.clear();
  for (std::size_t i = 0; i < inPos.size(); ++i) {
    if (wall_distance(inW, inPos[i]) < inRadius[i] + inExtra) outList.push_back(static_cast<std::uint32_t>(i));
  }
}

Box container_box(std::span<const WallRuntime> inWalls, double inMargin) noexcept {
  Box b;
  for (const auto& w : inWalls) {
    if (w.kind == WallSpec::Kind::cylinder_inner) {
      b.lo.x = std::max(b.lo.x, w.point.x - w.radius_m - inMargin);
      b.hi.x = std::min(b.hi.x, w.point.x + w.radius_m + inMargin);
      b.lo.y = std::max(b.lo.y, w.point.y - w.radius_m - inMargin);
      b.hi.y = std::min(b.hi.y, w.point.y + w.radius_m + inMargin);
    } else if (w.normal.x == 0.0 && w.normal.y == 0.0) {
      if (w.normal.z > 0.0) b.lo.z = std::max(b.lo.z, w.point.z - inMargin);
      if (w.normal.z < 0.0) b.hi.z = std::min(b.hi.z, w.point.z + inMargin);
    }
  }
  if (b.lo.x > b.hi.x) std::swap(b.lo.x, b.hi.x);
  if (b.lo.y > b.hi.y) std::swap(b.lo.y, b.hi.y);
  if (b.lo.z > b.hi.z) std::swap(b.lo.z, b.hi.z);
  return b;
}

}  // namespace rigtwin::sim::detail
