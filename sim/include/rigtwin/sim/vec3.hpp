#pragma once
// A plain 3-vector of doubles for the DEM hot loops. A trivially copyable aggregate (24 bytes) so
// arrays of it are contiguous and the compiler keeps the maths in registers; Eigen::Map views are
// available through as_eigen() for code that wants Eigen's algebra outside the inner loop.
#include <cmath>

#include <Eigen/Core>

namespace rigtwin::sim {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  constexpr Vec3& operator+=(const Vec3& inO) noexcept { x += inO.x; y += inO.y; z += inO.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& inO) noexcept { x -= inO.x; y -= inO.y; z -= inO.z; return *this; }
  constexpr Vec3& operator*=(double inS) noexcept { x *= inS; y *= inS; z *= inS; return *this; }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

[[nodiscard]] constexpr Vec3 operator+(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
[[nodiscard]] constexpr Vec3 operator-(const Vec3& a, const Vec3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
[[nodiscard]] constexpr Vec3 operator-(const Vec3& a) noexcept { return {-a.x, -a.y, -a.z}; }
[[nodiscard]] constexpr Vec3 operator*(double s, const Vec3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
[[nodiscard]] constexpr Vec3 operator*(const Vec3& a, double s) noexcept { return {a.x * s, a.y * s, a.z * s}; }
[[nodiscard]] constexpr double dot(const Vec3& a, const Vec3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
[[nodiscard]] constexpr Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
[[nodiscard]] constexpr double norm2(const Vec3& a) noexcept { return dot(a, a); }
[[nodiscard]] inline double norm(const Vec3& a) noexcept { return std::sqrt(dot(a, a)); }

/// Eigen view of one vector (no copy).
[[nodiscard]] inline Eigen::Map<const Eigen::Vector3d> as_eigen(const Vec3& inV) noexcept { return Eigen::Map<const Eigen::Vector3d>(&inV.x); }

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be tightly packed");

}  // namespace rigtwin::sim
