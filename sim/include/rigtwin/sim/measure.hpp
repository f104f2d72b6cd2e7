#pragma once
// Measurements taken the way the experiment takes them (issue 3, "Measurements"):
//  - exact solid volume of spheres inside a coaxial cylinder region (r_c, z0, z1): the paper's
//    horizontal slabs at positions A, B, C (5, 14, 23 mm above the floor, Yang et al. 2020,
//    Sec. 4) measured away from the side wall, and the peer region of peers/phi.py
//    (radius 0.7 R_c, z from floor + 3 d to z_surf - 3 d, z_surf = 99th percentile of centres);
//  - bulk packing density the Eq. 8 way: bed height read at 10 points round the circumference
//    plus the particle mass, through model::packing_density;
//  - coordination number (from a contact list or from positions with a gap tolerance);
//  - kinetic energy.
// Everything takes plain spans of SI arrays, so it works on the engine's particle store, on a
// data file or on a dump alike. Volumes are exact (analytic caps; a cylinder cut by piecewise,
// singularity-mapped Gauss-Legendre quadrature of the disc/circle lens area), not centre counts.
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace rigtwin::sim {

/// Read-only view of sphere centres and radii (m); all spans have the same length.
struct SphereSpan {
  std::span<const double> x, y, z, r;
  [[nodiscard]] std::size_t size() const noexcept { return r.size(); }
};

/// A region bounded by a vertical cylinder of radius `radius_m` about (axis_x_m, axis_y_m) and
/// the planes z = z_lo_m and z = z_hi_m. radius_m = +inf gives a plain horizontal slab.
struct CylinderRegion {
  double radius_m = 0.0;
  double z_lo_m = 0.0;
  double z_hi_m = 0.0;
  double axis_x_m = 0.0;
  double axis_y_m = 0.0;
  [[nodiscard]] double volume_m3() const noexcept;
};

/// Area (m^2) of the intersection of two discs of radii a and b whose centres are s apart.
[[nodiscard]] double disc_lens_area(double a, double b, double s) noexcept;

/// Exact volume (m^3) of one sphere (centre x, y, z, radius r) inside `region`.
/// Planes only: analytic caps. Cut by the cylinder: the lens area A(z) of the sphere's
/// cross-section and the cylinder's disc is integrated over z in pieces split where A(z) has a
/// kink (rho(z) = |R - s| and R + s), each piece mapped by z = m + h sin(pi t / 2) so that the
/// square-root behaviour at the piece ends becomes analytic, then 24-point Gauss-Legendre:
/// relative error ~1e-12 (tested against Monte Carlo and analytic limits).
[[nodiscard]] double sphere_volume_in_region(double x, double y, double z, double r,
                                             const CylinderRegion& region) noexcept;

/// Sum of the exact sphere volumes inside the region (m^3).
[[nodiscard]] double solid_volume_in_region(const SphereSpan& spheres, const CylinderRegion& region);
/// Solid fraction inside the region: solid volume / region volume. Throws InputError("region")
/// for an empty or non-finite region.
[[nodiscard]] double packing_fraction_in_region(const SphereSpan& spheres, const CylinderRegion& region);

/// Horizontal slab measurement at a height above the floor (the paper's A, B, C).
struct SlabSpec {
  double centre_above_floor_m = 0.0;  ///< e.g. 5e-3 for position A
  double thickness_m = 0.0;           ///< slab height, e.g. a few particle diameters
};
struct SlabResult {
  SlabSpec spec;
  CylinderRegion region;
  double packing_fraction = 0.0;
};
/// The paper's positions A, B, C (5, 14, 23 mm above the floor of its 30 mm container).
[[nodiscard]] std::vector<SlabSpec> paper_positions_abc(double thickness_m);
/// One result per slab. Each slab is cut laterally at `measure_radius_m` (the side wall is
/// excluded: use e.g. R_c - 3 d). Throws InputError("slabs[i]") for a slab that is empty or
/// reaches below the floor.
[[nodiscard]] std::vector<SlabResult> slab_packing_fractions(const SphereSpan& spheres,
                                                             std::span<const SlabSpec> slabs,
                                                             double floor_z_m,
                                                             double measure_radius_m,
                                                             double axis_x_m = 0.0,
                                                             double axis_y_m = 0.0);

/// The peer region of peers/phi.py: radius `radius_fraction` x R_c, from floor + 3 d to
/// z_surf - 3 d, z_surf the 99th percentile of centre heights (index floor(0.99 N) of the
/// sorted heights, exactly as phi.py).
struct PeerRegionResult {
  CylinderRegion region;
  double surface_z_m = 0.0;
  double packing_fraction = 0.0;   ///< NaN when the bed is too shallow (z_hi <= z_lo)
  double centre_count_fraction = 0.0;  ///< phi.py's centre-count estimate, for reference
  double bulk_fraction = 0.0;          ///< total solid / (pi R_c^2 z_surf), as phi.py prints
};
[[nodiscard]] PeerRegionResult peer_packing_fraction(const SphereSpan& spheres,
                                                     double container_radius_m,
                                                     double floor_z_m, double diameter_m,
                                                     double radius_fraction = 0.7,
                                                     double margin_diameters = 3.0);

/// Bed height read the Eq. 8 way: a flat-ended gauge of radius `probe_radius_m` lowered at
/// `count` evenly spaced angles, its axis `probe_radius_m` inside the side wall; each reading
/// is the height above the floor where the gauge first touches a sphere. Readings where no
/// sphere lies under the gauge are 0.
struct BedHeightProbe {
  double container_radius_m = 0.0;
  double floor_z_m = 0.0;
  double probe_radius_m = 0.0;
  std::size_t count = 10;   ///< the paper reads 10 points round the circumference
  double start_angle_rad = 0.0;
  double axis_x_m = 0.0;
  double axis_y_m = 0.0;
};
[[nodiscard]] std::vector<double> bed_heights(const SphereSpan& spheres, const BedHeightProbe& probe);

/// Eq. 8 from a simulated bed: heights from bed_heights(), powder mass = sum of masses, and
/// particle density = total mass / total sphere volume, through model::packing_density.
struct BulkDensityResult {
  std::vector<double> heights_m;
  double mean_height_m = 0.0;
  double powder_mass_kg = 0.0;
  double particle_density_kg_m3 = 0.0;
  double packing_density = 0.0;      ///< Eq. 8
  double standard_uncertainty = 0.0; ///< from the height spread only (no balance, no tolerance)
};
[[nodiscard]] BulkDensityResult bulk_density_eq8(const SphereSpan& spheres,
                                                 std::span<const double> mass_kg,
                                                 const BedHeightProbe& probe);

/// Mean coordination number 2 N_c / N from a contact list (pairs of particle indices; wall
/// contacts excluded by the caller). Pairs naming an index >= count throw InputError.
[[nodiscard]] double coordination_number(std::span<const std::pair<std::uint32_t, std::uint32_t>> contacts,
                                         std::size_t count);
/// Contacts found from positions: pairs with |x_i - x_j| < r_i + r_j + gap_tolerance_m, by a
/// cell grid (O(N)). Returned with i < j, sorted.
[[nodiscard]] std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts_from_positions(
    const SphereSpan& spheres, double gap_tolerance_m);
/// Coordination number counting only particles whose centre is inside `region` (each of their
/// contacts counts, whoever the partner), which keeps wall and surface particles out.
[[nodiscard]] double coordination_number_in_region(
    const SphereSpan& spheres, std::span<const std::pair<std::uint32_t, std::uint32_t>> contacts,
    const CylinderRegion& region);

/// Translational kinetic energy sum 1/2 m v^2 (J).
[[nodiscard]] double translational_kinetic_energy(std::span<const double> mass_kg,
                                                  std::span<const double> vx,
                                                  std::span<const double> vy,
                                                  std::span<const double> vz);
/// Rotational kinetic energy of solid spheres sum 1/2 (2/5 m r^2) omega^2 (J).
[[nodiscard]] double rotational_kinetic_energy(std::span<const double> mass_kg,
                                               std::span<const double> radius_m,
                                               std::span<const double> wx,
                                               std::span<const double> wy,
                                               std::span<const double> wz);

}  // namespace rigtwin::sim
