// Exact sphere/region volumes and the experiment-style measurements (see measure.hpp).
#include "rigtwin/sim/measure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "rigtwin/model/density.hpp"
#include "rigtwin/model/measuring_positions.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/gauss_legendre.hpp"

namespace rigtwin::sim {
namespace {

constexpr double cPi = std::numbers::pi;
constexpr std::size_t cGaussPoints = 24;

// Volume of the sphere slice between u0 and u1 (heights relative to its centre, |u| <= r).
double slab_volume(double r, double u0, double u1) noexcept {
  auto prim = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return cPi * (prim(u1) - prim(u0));
}

// x - sin x without cancellation for small x (series to x^13, relative error < 1e-17 for x < 0.5).
double x_minus_sin(double x) noexcept {
  if (std::abs(x) > 0.5) return x - std::sin(x);
  const double x2 = x * x;
  double term = x * x2 / 6.0;
  double sum = 0.0;
  for (int k = 1; k <= 6; ++k) {
    sum += term;
    term *= -x2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
  }
  return sum;
}

// Area of the segment of a disc of radius rho cut off by a chord at signed distance d from the
// centre, with half-chord h (h^2 + d^2 = rho^2): (rho^2 / 2)(phi - sin phi), phi = 2 atan2(h, d).
// Stable for thin segments of large discs, where rho^2 acos(d / rho) - d h cancels.
double segment_area(double rho, double d, double h) noexcept {
  const double phi = 2.0 * std::atan2(h, d);
  return 0.5 * rho * rho * x_minus_sin(phi);
}

// Integral of the lens area between the sphere's cross-section disc and the cylinder's disc
// over the sphere's polar angle theta in [t0, t1] (z - zc = r cos theta, rho = r sin theta,
// dz = rho dtheta), which has no square-root singularity at the poles. The map
// theta = m + h sin(pi t / 2) turns the (theta - theta_k)^{3/2} behaviour at the piece ends
// (tangency of the two circles) into analytic functions of t.
double lens_piece(double r, double radius, double s, double t0, double t1) noexcept {
  const auto& g = model::gauss_legendre<cGaussPoints>();
  const double m = 0.5 * (t0 + t1);
  const double h = 0.5 * (t1 - t0);
  double acc = 0.0;
  for (std::size_t k = 0; k < cGaussPoints; ++k) {
    const double phase = 0.5 * cPi * g.node[k];
    const double th = m + h * std::sin(phase);
    const double rho = r * std::sin(th);
    if (rho <= 0.0) continue;
    acc += g.weight[k] * std::cos(phase) * disc_lens_area(rho, radius, s) * rho;
  }
  return acc * h * 0.5 * cPi;
}

void check_region(const CylinderRegion& region, const char* where) {
  if (!(region.radius_m > 0.0) || !(region.z_hi_m > region.z_lo_m) || !std::isfinite(region.z_lo_m) ||
      !std::isfinite(region.z_hi_m) || !std::isfinite(region.axis_x_m) || !std::isfinite(region.axis_y_m)) {
    throw InputError(where, "expected radius > 0 and z_hi > z_lo (finite), got radius " +
                                std::to_string(region.radius_m) + " m, z [" + std::to_string(region.z_lo_m) +
                                ", " + std::to_string(region.z_hi_m) + "] m");
  }
}

}  // namespace

double CylinderRegion::volume_m3() const noexcept { return cPi * radius_m * radius_m * (z_hi_m - z_lo_m); }

double disc_lens_area(double a, double b, double s) noexcept {
  if (a <= 0.0 || b <= 0.0 || s >= a + b) return 0.0;
  if (s <= std::abs(a - b)) {
    const double m = std::min(a, b);
    return cPi * m * m;
  }
  // Chord at distance d1 from a's centre (d2 = s - d1 from b's); (s - b)(s + b) rather than
  // s^2 - b^2 so that a small disc on a large one's rim keeps its digits.
  const double d1 = ((s - b) * (s + b) + a * a) / (2.0 * s);
  const double d2 = s - d1;
  const double h = std::sqrt(std::max(0.0, (a - d1) * (a + d1)));
  return segment_area(a, d1, h) + segment_area(b, d2, h);
}

double sphere_volume_in_region(double x, double y, double z, double r, const CylinderRegion& region) noexcept {
  const double lo = std::max(z - r, region.z_lo_m);
  const double hi = std::min(z + r, region.z_hi_m);
  if (!(hi > lo) || !(r > 0.0) || !(region.radius_m > 0.0)) return 0.0;
  const double radius = region.radius_m;
  const double s = std::hypot(x - region.axis_x_m, y - region.axis_y_m);
  if (s - r >= radius) return 0.0;
  if (s + r <= radius || std::isinf(radius)) return slab_volume(r, lo - z, hi - z);

  // Polar-angle limits of the slab part (theta = 0 at the top pole).
  const double t_lo = std::acos(std::clamp((hi - z) / r, -1.0, 1.0));
  const double t_hi = std::acos(std::clamp((lo - z) / r, -1.0, 1.0));
  // Break where the lens area changes regime: rho = |R - s| (the sphere's section touches the
  // cylinder circle from inside or outside) and rho = R + s (the section swallows the disc).
  std::array<double, 6> cuts{};
  std::size_t n = 0;
  cuts[n++] = t_lo;
  for (const double c : {std::abs(radius - s), radius + s}) {
    if (c >= r) continue;
    const double a = std::asin(c / r);
    for (const double t : {a, cPi - a}) {
      if (t > t_lo && t < t_hi) cuts[n++] = t;
    }
  }
  cuts[n++] = t_hi;
  // At most 6 entries: insertion sort (std::sort on a short std::array trips GCC 12's
  // -Warray-bounds false positive).
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i; j > 0 && cuts[j - 1] > cuts[j]; --j) std::swap(cuts[j - 1], cuts[j]);
  }
  double v = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (cuts[k + 1] > cuts[k]) v += lens_piece(r, radius, s, cuts[k], cuts[k + 1]);
  }
  return v;
}

double solid_volume_in_region(const SphereSpan& spheres, const CylinderRegion& region) {
  const std::size_t n = spheres.size();
  if (spheres.x.size() != n || spheres.y.size() != n || spheres.z.size() != n) {
    throw InputError("spheres", "x, y, z and r must have the same length");
  }
  double v = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    v += sphere_volume_in_region(spheres.x[i], spheres.y[i], spheres.z[i], spheres.r[i], region);
  }
  return v;
}

double packing_fraction_in_region(const SphereSpan& spheres, const CylinderRegion& region) {
  check_region(region, "region");
  if (std::isinf(region.radius_m)) throw InputError("region", "a packing fraction needs a finite radius");
  return solid_volume_in_region(spheres, region) / region.volume_m3();
}

std::vector<SlabSpec> paper_positions_abc(double thickness_m) {
  // Yang et al. 2020, Sec. 4.1: A, B, C above the floor (model/measuring_positions.hpp).
  const auto& h = model::cPaperPositionHeights_m;
  return {{h[0], thickness_m}, {h[1], thickness_m}, {h[2], thickness_m}};
}

std::vector<SlabResult> slab_packing_fractions(const SphereSpan& spheres, std::span<const SlabSpec> slabs,
                                               double floor_z_m, double measure_radius_m, double axis_x_m,
                                               double axis_y_m) {
  std::vector<SlabResult> out;
  out.reserve(slabs.size());
  for (std::size_t i = 0; i < slabs.size(); ++i) {
    const SlabSpec& s = slabs[i];
    const std::string where = "slabs[" + std::to_string(i) + "]";
    if (!(s.thickness_m > 0.0) || !(s.centre_above_floor_m - 0.5 * s.thickness_m >= 0.0)) {
      throw InputError(where, "expected thickness > 0 and the slab above the floor, got centre " +
                                  std::to_string(s.centre_above_floor_m) + " m, thickness " +
                                  std::to_string(s.thickness_m) + " m");
    }
    SlabResult r;
    r.spec = s;
    r.region = CylinderRegion{measure_radius_m, floor_z_m + s.centre_above_floor_m - 0.5 * s.thickness_m,
                              floor_z_m + s.centre_above_floor_m + 0.5 * s.thickness_m, axis_x_m, axis_y_m};
    check_region(r.region, where.c_str());
    r.packing_fraction = solid_volume_in_region(spheres, r.region) / r.region.volume_m3();
    out.push_back(r);
  }
  return out;
}

PeerRegionResult peer_packing_fraction(const SphereSpan& spheres, double container_radius_m, double floor_z_m,
                                       double diameter_m, double radius_fraction, double margin_diameters) {
  const std::size_t n = spheres.size();
  if (n == 0) throw InputError("spheres", "no particles to measure");
  PeerRegionResult res;
  std::vector<double> zs(spheres.z.begin(), spheres.z.end());
  std::sort(zs.begin(), zs.end());
  // phi.py: zs[min(N - 1, int(0.99 N))]
  const auto k = std::min(n - 1, static_cast<std::size_t>(0.99 * static_cast<double>(n)));
  res.surface_z_m = zs[k];
  res.region = CylinderRegion{radius_fraction * container_radius_m, floor_z_m + margin_diameters * diameter_m,
                              res.surface_z_m - margin_diameters * diameter_m, 0.0, 0.0};
  double vtot = 0.0;
  double vcentre = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = 4.0 / 3.0 * cPi * spheres.r[i] * spheres.r[i] * spheres.r[i];
    vtot += v;
    if (std::hypot(spheres.x[i], spheres.y[i]) < res.region.radius_m && spheres.z[i] > res.region.z_lo_m &&
        spheres.z[i] < res.region.z_hi_m) {
      vcentre += v;
    }
  }
  res.bulk_fraction = vtot / (cPi * container_radius_m * container_radius_m * (res.surface_z_m - floor_z_m));
  if (!(res.region.z_hi_m > res.region.z_lo_m)) {
    res.packing_fraction = std::numeric_limits<double>::quiet_NaN();
    res.centre_count_fraction = std::numeric_limits<double>::quiet_NaN();
    return res;
  }
  res.packing_fraction = solid_volume_in_region(spheres, res.region) / res.region.volume_m3();
  res.centre_count_fraction = vcentre / res.region.volume_m3();
  return res;
}

std::vector<double> bed_heights(const SphereSpan& spheres, const BedHeightProbe& probe) {
  if (!(probe.container_radius_m > 0.0) || !(probe.probe_radius_m > 0.0) ||
      !(probe.probe_radius_m < probe.container_radius_m) || probe.count == 0) {
    throw InputError("bed_height_probe", "expected 0 < probe radius < container radius and count >= 1");
  }
  std::vector<double> heights(probe.count, 0.0);
  const double ring = probe.container_radius_m - probe.probe_radius_m;
  const double p = probe.probe_radius_m;
  for (std::size_t k = 0; k < probe.count; ++k) {
    const double th = probe.start_angle_rad + 2.0 * cPi * static_cast<double>(k) / static_cast<double>(probe.count);
    const double px = probe.axis_x_m + ring * std::cos(th);
    const double py = probe.axis_y_m + ring * std::sin(th);
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const double r = spheres.r[i];
      const double hd = std::hypot(spheres.x[i] - px, spheres.y[i] - py);
      if (hd >= r + p) continue;
      // A flat gauge face of radius p rests on the sphere's top if the centre is under the face,
      // otherwise on the sphere's shoulder at horizontal distance hd - p from its centre.
      const double t = hd <= p ? spheres.z[i] + r : spheres.z[i] + std::sqrt(r * r - (hd - p) * (hd - p));
      top = std::max(top, t);
    }
    heights[k] = std::isfinite(top) ? std::max(0.0, top - probe.floor_z_m) : 0.0;
  }
  return heights;
}

BulkDensityResult bulk_density_eq8(const SphereSpan& spheres, std::span<const double> mass_kg,
                                   const BedHeightProbe& probe) {
  if (mass_kg.size() != spheres.size() || spheres.size() == 0) {
    throw InputError("mass_kg", "expected one mass per particle and at least one particle");
  }
  BulkDensityResult res;
  res.heights_m = bed_heights(spheres, probe);
  double vtot = 0.0;
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    res.powder_mass_kg += mass_kg[i];
    vtot += 4.0 / 3.0 * cPi * spheres.r[i] * spheres.r[i] * spheres.r[i];
  }
  res.particle_density_kg_m3 = res.powder_mass_kg / vtot;
  model::DensityInput in;
  in.powder_mass_kg = res.powder_mass_kg;
  in.particle_density_kg_m3 = res.particle_density_kg_m3;
  in.container_diameter_m = 2.0 * probe.container_radius_m;
  in.heights_m = res.heights_m;
  in.required_heights = probe.count;
  // A simulation weighs and sizes exactly; tiny positive values keep the GUM budget defined
  // while contributing nothing (the height spread is the only real uncertainty here).
  in.balance_resolution_kg = 1e-12 * res.powder_mass_kg;
  in.diameter_tolerance_m = 1e-12 * in.container_diameter_m;
  const model::DensityResult d = model::packing_density(in);
  res.mean_height_m = d.mean_height_m;
  res.packing_density = d.packing_density;
  res.standard_uncertainty = d.standard_uncertainty;
  return res;
}

double coordination_number(std::span<const std::pair<std::uint32_t, std::uint32_t>> contacts, std::size_t count) {
  if (count == 0) return 0.0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts[k].first >= count || contacts[k].second >= count) {
      throw InputError("contacts[" + std::to_string(k) + "]",
                       "particle index out of range (count " + std::to_string(count) + ")");
    }
  }
  return 2.0 * static_cast<double>(contacts.size()) / static_cast<double>(count);
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts_from_positions(const SphereSpan& spheres,
                                                                             double gap_tolerance_m) {
  const std::size_t n = spheres.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  if (n < 2) return out;
  double rmax = 0.0;
  double xmin = spheres.x[0], ymin = spheres.y[0], zmin = spheres.z[0];
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, spheres.r[i]);
    xmin = std::min(xmin, spheres.x[i]);
    ymin = std::min(ymin, spheres.y[i]);
    zmin = std::min(zmin, spheres.z[i]);
  }
  const double cell = 2.0 * rmax + std::max(0.0, gap_tolerance_m);
  if (!(cell > 0.0)) return out;
  // Sort particles by a 63-bit cell key; neighbours are found by binary search of the 27 cells.
  auto cell_of = [&](double v, double v0) { return static_cast<std::int64_t>(std::floor((v - v0) / cell)); };
  auto key = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    return (static_cast<std::uint64_t>(a) << 42) | (static_cast<std::uint64_t>(b) << 21) | static_cast<std::uint64_t>(c);
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    keyed[i] = {key(cell_of(spheres.x[i], xmin), cell_of(spheres.y[i], ymin), cell_of(spheres.z[i], zmin)),
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t cx = cell_of(spheres.x[i], xmin), cy = cell_of(spheres.y[i], ymin),
                       cz = cell_of(spheres.z[i], zmin);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          if (cx + dx < 0 || cy + dy < 0 || cz + dz < 0) continue;
          const std::uint64_t kk = key(cx + dx, cy + dy, cz + dz);
          auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(kk, std::uint32_t{0}));
          for (; it != keyed.end() && it->first == kk; ++it) {
            const std::size_t j = it->second;
            if (j <= i) continue;
            const double ex = spheres.x[i] - spheres.x[j], ey = spheres.y[i] - spheres.y[j],
                         ez = spheres.z[i] - spheres.z[j];
            const double reach = spheres.r[i] + spheres.r[j] + gap_tolerance_m;
            if (ex * ex + ey * ey + ez * ez < reach * reach) {
              out.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
            }
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

double coordination_number_in_region(const SphereSpan& spheres,
                                     std::span<const std::pair<std::uint32_t, std::uint32_t>> contacts,
                                     const CylinderRegion& region) {
  const std::size_t n = spheres.size();
  std::vector<char> inside(n, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::hypot(spheres.x[i] - region.axis_x_m, spheres.y[i] - region.axis_y_m);
    if (s < region.radius_m && spheres.z[i] >= region.z_lo_m && spheres.z[i] <= region.z_hi_m) {
      inside[i] = 1;
      ++count;
    }
  }
  if (count == 0) return 0.0;
  std::size_t ends = 0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto [a, b] = contacts[k];
    if (a >= n || b >= n) throw InputError("contacts[" + std::to_string(k) + "]", "particle index out of range");
    ends += static_cast<std::size_t>(inside[a]) + static_cast<std::size_t>(inside[b]);
  }
  return static_cast<double>(ends) / static_cast<double>(count);
}

double translational_kinetic_energy(std::span<const double> mass_kg, std::span<const double> vx,
                                    std::span<const double> vy, std::span<const double> vz) {
  double e = 0.0;
  for (std::size_t i = 0; i < mass_kg.size(); ++i) {
    e += 0.5 * mass_kg[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
  }
  return e;
}

double rotational_kinetic_energy(std::span<const double> mass_kg, std::span<const double> radius_m,
                                 std::span<const double> wx, std::span<const double> wy,
                                 std::span<const double> wz) {
  double e = 0.0;
  for (std::size_t i = 0; i < mass_kg.size(); ++i) {
    const double inertia = 0.4 * mass_kg[i] * radius_m[i] * radius_m[i];
    e += 0.5 * inertia * (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  }
  return e;
}

}  // namespace rigtwin::sim
