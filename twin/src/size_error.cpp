// The twin's finite-size error (see size_error.hpp).
#include "rigtwin/twin/size_error.hpp"

#include <cmath>

namespace rigtwin::twin {

SizeError size_error(std::int64_t particles, const SizeLaw& law) noexcept {
  const double scale = particles > 0 ? std::cbrt(1.0 / static_cast<double>(particles)) : 1.0;
  SizeError e;
  e.value = law.c * scale;
  e.u = std::abs(law.c_u) * scale;
  e.u_size = std::hypot(e.value, e.u);
  return e;
}

}  // namespace rigtwin::twin
