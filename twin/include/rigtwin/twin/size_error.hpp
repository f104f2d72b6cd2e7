#pragma once
// The twin's finite-size error (issue 14 "Error bars from replicas and size"; docs/twin.md
// "Finite size"): a prediction made on a bed of N particles differs from the one a bed of many
// particles would give by e(N) = rho(N) - rho_inf. bench/twin_size_study.py measured it on
// experiment 5 of the demo (30 +- 6 um iron, 24 Hz; 3 replicas at each of 806, 1 600 and 3 200
// particles, the default step rule, cap and window; docs/twin_size.json, 2026-12-17) and fitted
//   rho(N) = rho_inf + c N^(-1/3)
// by least squares over the nine replicas' own values, u from their residual scatter (7 dof): the
// looser layers at the container's wall and at the free surface hold a share of the bed
// ~ surface / volume ~ N^(-1/3) for a bed scaled at a fixed aspect ratio, which the twin's
// container is (twin/scene.hpp: the real container's aspect, at least 20 radii).
// e(N) = c N^(-1/3), u(e) = u(c) N^(-1/3).
//
// The prediction stores e and u(e) and adds u_size = sqrt(e^2 + u(e)^2) to its u rather than
// shifting its value by -e: c is one bed's measurement, and a powder of other size spread or
// cohesion layers at its walls differently, so e is a stated doubt, not a correction. Two laws:
// one for the value corrected to the real container (the wall-layer correction leaves little of
// the trend), one for the twin's raw reading (--container-correction none), which keeps it all.
#include <cstdint>

namespace rigtwin::twin {

struct SizeLaw {
  double c = 0.0;    ///< rho(N) - rho_inf = c N^(-1/3)
  double c_u = 0.0;  ///< its standard uncertainty (Birge-scaled where chi2/dof > 1)
};

/// Fitted by bench/twin_size_study.py (docs/twin_size.json "size_fit_replicas_corrected" and
/// "size_fit_replicas"). Corrected: c = +0.100 +- 0.080, e(806) = +0.011 +- 0.009 (not resolved:
/// the correction leaves no significant trend). Raw: c = -0.632 +- 0.074, e(806) = -0.068 +- 0.008,
/// the trend the correction removes (its own values at the three sizes, 0.073, 0.054 and 0.044,
/// are 0.68, 0.63 and 0.64 N^(-1/3)).
inline constexpr SizeLaw cSizeLawCorrected{0.0997, 0.0801};
inline constexpr SizeLaw cSizeLawRaw{-0.632, 0.0745};

struct SizeError {
  double value = 0.0;  ///< e(N) = rho(N) - rho_inf
  double u = 0.0;      ///< u(e)
  double u_size = 0.0; ///< what the prediction's u takes in: sqrt(e^2 + u(e)^2)
};

/// e(N) for a bed of `particles` (> 0) under `law`.
[[nodiscard]] SizeError size_error(std::int64_t particles, const SizeLaw& law) noexcept;

}  // namespace rigtwin::twin
