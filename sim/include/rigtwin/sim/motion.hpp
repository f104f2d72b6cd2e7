#pragma once
// Rigid container motion, one law per axis (x, y, z). The walls that move follow the displacement
// D(t) exactly (positions are set from D(t), never integrated, so they cannot drift) and their
// velocity D'(t) enters the contact's relative velocity.
#include <array>
#include <limits>
#include <variant>
#include <vector>

#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// The axis does not move.
struct NoMotion {
  friend bool operator==(const NoMotion&, const NoMotion&) = default;
};

/// Eq. 15-16: S = A r(tau) sin(2 pi f tau + phi), tau = t - start, with an optional C1 ramp
/// r(tau) = (1 - cos(pi tau / ramp)) / 2 for tau < ramp (r = 1 without ramp). Before `start` the
/// axis rests at S(start), so a nonzero phase without ramp starts with a velocity jump only.
struct SineMotion {
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
  double start_s = 0.0;
  double ramp_s = 0.0;
  friend bool operator==(const SineMotion&, const SineMotion&) = default;
};

/// The peer scene S2 floor: S = A (1 - cos 2 pi f (t - start)), starting at rest at S = 0
/// (LAMMPS `wiggle`), see shared/peer-scene.md.
struct OneMinusCosMotion {
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double start_s = 0.0;
  friend bool operator==(const OneMinusCosMotion&, const OneMinusCosMotion&) = default;
};

/// A measured displacement time series, linearly interpolated (velocity = slope of the segment);
/// held at the first / last value outside the samples. Times strictly increasing.
struct SampledMotion {
  std::vector<double> times_s;
  std::vector<double> displacement_m;
  friend bool operator==(const SampledMotion&, const SampledMotion&) = default;
};

using AxisMotion = std::variant<NoMotion, SineMotion, OneMinusCosMotion, SampledMotion>;

struct ContainerMotion {
  std::array<AxisMotion, 3> axes{};  ///< x, y, z
  /// A fade-out applied to every axis: D(t) e(t) with e = 1 before fade_start_s, (1 + cos(pi u)) / 2
  /// for u = (t - fade_start_s) / fade_length_s in [0, 1], 0 after (C1: position and velocity
  /// continuous). Set at run time by the stage runner when a stop rule ends a vibration early
  /// (not a scene key); +inf: no fade.
  double fade_start_s = std::numeric_limits<double>::infinity();
  double fade_length_s = 0.0;
  /// Displacement (m) and velocity (m/s) at time t (s).
  [[nodiscard]] Vec3 displacement(double inT) const;
  [[nodiscard]] Vec3 velocity(double inT) const;
  [[nodiscard]] bool moves() const noexcept;
  /// Upper bound of |velocity| over all time (m/s), for the energy runaway check.
  [[nodiscard]] double peak_speed() const;
  /// Throws rigtwin::InputError naming `inWhere` for negative amplitudes, non-positive
  /// frequencies or unsorted samples.
  void validate(const char* inWhere) const;
  friend bool operator==(const ContainerMotion&, const ContainerMotion&) = default;
};

[[nodiscard]] double axis_displacement(const AxisMotion& inM, double inT);
[[nodiscard]] double axis_velocity(const AxisMotion& inM, double inT);
/// The lowest frequency of the periodic axes (sine, one_minus_cos) in Hz; +inf when no axis is
/// periodic. A vibrate stage's `cycles` count periods of this frequency.
[[nodiscard]] double lowest_frequency_hz(const ContainerMotion& inMotion) noexcept;

}  // namespace rigtwin::sim
