// Exact sphere/region volumes and the experiment-style measurements (sim/measure.hpp).
// References: analytic cap and sphere-cylinder volumes, Monte Carlo, lattice solid fractions
// (simple cubic pi/6, FCC pi/(3 sqrt 2)), and peers/phi.py on a committed dump.
#include "rigtwin/sim/measure.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "rigtwin/model/error.hpp"

namespace rigtwin::sim {
namespace {

constexpr double cPi = std::numbers::pi;

double sphere_volume(double r) { return 4.0 / 3.0 * cPi * r * r * r; }

// Monte Carlo estimate of the sphere volume inside the region, with its standard error.
struct McEstimate {
  double value;
  double sigma;
};
McEstimate monte_carlo(double x, double y, double z, double r, const CylinderRegion& reg, int n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hit = 0;
  int in_sphere = 0;
  for (int k = 0; k < n; ++k) {
    const double a = u(rng), b = u(rng), c = u(rng);
    if (a * a + b * b + c * c > 1.0) continue;
    ++in_sphere;
    const double px = x + r * a, py = y + r * b, pz = z + r * c;
    if (pz >= reg.z_lo_m && pz <= reg.z_hi_m && std::hypot(px - reg.axis_x_m, py - reg.axis_y_m) <= reg.radius_m) ++hit;
  }
  const double p = static_cast<double>(hit) / in_sphere;
  const double v = sphere_volume(r);
  return {p * v, v * std::sqrt(p * (1.0 - p) / in_sphere)};
}

// Independent reference: composite 4-point Gauss over 100000 equal intervals of the polar
// angle, with no breakpoints and no end mapping, so it shares only the lens area with the rule
// under test (kinks cost it ~h^2.5 ~ 1e-12 relative).
double composite_reference(double x, double y, double z, double r, const CylinderRegion& reg) {
  const double lo = std::max(z - r, reg.z_lo_m), hi = std::min(z + r, reg.z_hi_m);
  if (hi <= lo) return 0.0;
  const double s = std::hypot(x - reg.axis_x_m, y - reg.axis_y_m);
  const double t0 = std::acos(std::clamp((hi - z) / r, -1.0, 1.0));
  const double t1 = std::acos(std::clamp((lo - z) / r, -1.0, 1.0));
  const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const int n = 100000;
  const double h = (t1 - t0) / n;
  double acc = 0.0;
  for (int i = 0; i < n; ++i) {
    const double m = t0 + (i + 0.5) * h;
    for (int k = 0; k < 4; ++k) {
      const double rho = r * std::sin(m + 0.5 * h * gx[k]);
      acc += gw[k] * 0.5 * h * disc_lens_area(rho, reg.radius_m, s) * rho;
    }
  }
  return acc;
}

TEST(DiscLensArea, LimitsAndEqualDiscsFormula) {
  EXPECT_EQ(disc_lens_area(1.0, 2.0, 3.5), 0.0);           // apart
  EXPECT_DOUBLE_EQ(disc_lens_area(1.0, 2.0, 0.5), cPi);    // small disc inside
  EXPECT_DOUBLE_EQ(disc_lens_area(3.0, 2.0, 0.5), 4.0 * cPi);
  // Two equal discs of radius a, centres s apart: 2 a^2 acos(s / 2a) - (s / 2) sqrt(4 a^2 - s^2).
  const double a = 1.3, s = 0.9;
  EXPECT_NEAR(disc_lens_area(a, a, s), 2 * a * a * std::acos(s / (2 * a)) - 0.5 * s * std::sqrt(4 * a * a - s * s),
              1e-14);
}

TEST(SphereVolumeInRegion, WhollyInsideIsTheSphereVolume) {
  const CylinderRegion reg{1.0, -1.0, 1.0};
  EXPECT_NEAR(sphere_volume_in_region(0.1, -0.2, 0.05, 0.3, reg), sphere_volume(0.3), 1e-15);
  EXPECT_EQ(sphere_volume_in_region(0.0, 0.0, 2.0, 0.3, reg), 0.0);   // above
  EXPECT_EQ(sphere_volume_in_region(1.5, 0.0, 0.0, 0.3, reg), 0.0);   // outside the cylinder
  EXPECT_EQ(sphere_volume_in_region(1.3, 0.0, 0.0, 0.3, reg), 0.0);   // touching from outside
}

TEST(SphereVolumeInRegion, PlaneCutIsTheAnalyticCap) {
  // Cap of height h: pi h^2 (3 r - h) / 3.
  const double r = 0.4;
  for (const double h : {0.01, 0.1, 0.4, 0.55, 0.79}) {
    const CylinderRegion above{10.0, r - h, 5.0};   // sphere centred at z = 0, plane at r - h
    EXPECT_NEAR(sphere_volume_in_region(0.0, 0.0, 0.0, r, above), cPi * h * h * (3 * r - h) / 3.0, 1e-15) << h;
    const CylinderRegion below{10.0, -5.0, -r + h};
    EXPECT_NEAR(sphere_volume_in_region(1.0, 2.0, 0.0, r, below), cPi * h * h * (3 * r - h) / 3.0, 1e-15) << h;
  }
}

TEST(SphereVolumeInRegion, CoaxialCylinderThroughTheSphereIsAnalytic) {
  // Sphere of radius r on the axis of a cylinder of radius a < r:
  // V = 4 pi / 3 (r^3 - (r^2 - a^2)^{3/2}) (the sphere minus its two polar caps' complement).
  const double r = 1.0;
  for (const double a : {0.05, 0.3, 0.7, 0.99, 0.999999}) {
    const CylinderRegion reg{a, -2.0, 2.0};
    const double exact = 4.0 * cPi / 3.0 * (r * r * r - std::pow(r * r - a * a, 1.5));
    EXPECT_NEAR(sphere_volume_in_region(0.0, 0.0, 0.0, r, reg) / exact, 1.0, 1e-12) << a;
  }
}

TEST(SphereVolumeInRegion, CoaxialCylinderAndSlabIsAnalytic) {
  // Section area pi min(r^2 - u^2, a^2); integrate over u in [u0, u1] by hand.
  const double r = 1.0, a = 0.6, w = std::sqrt(r * r - a * a);  // regime change at |u| = 0.8
  const double u0 = -0.3, u1 = 0.95;
  const double exact = cPi * a * a * (w - u0) + cPi * ((r * r * u1 - u1 * u1 * u1 / 3) - (r * r * w - w * w * w / 3));
  const CylinderRegion reg{a, u0, u1};
  EXPECT_NEAR(sphere_volume_in_region(0.0, 0.0, 0.0, r, reg) / exact, 1.0, 1e-12);
}

TEST(SphereVolumeInRegion, CutByTheCylinderWallMatchesMonteCarlo) {
  // Off-axis spheres straddling the wall, including one bigger than the cylinder.
  struct Case {
    double s, r, radius, zlo, zhi;
  };
  const Case cases[] = {{1.0, 0.3, 1.0, -1, 1},     {0.85, 0.3, 1.0, -1, 1}, {1.2, 0.3, 1.0, -1, 1},
                        {0.9, 0.3, 1.0, 0.1, 0.2},  {0.2, 1.5, 0.5, -1, 1},  {0.3, 0.4, 0.2, -0.1, 0.3}};
  for (const Case& c : cases) {
    const CylinderRegion reg{c.radius, c.zlo, c.zhi, 0.1, -0.2};
    const double x = 0.1 + c.s * std::cos(0.7), y = -0.2 + c.s * std::sin(0.7), z = 0.05;
    const double v = sphere_volume_in_region(x, y, z, c.r, reg);
    const McEstimate mc = monte_carlo(x, y, z, c.r, reg, 4'000'000);
    EXPECT_NEAR(v, mc.value, 4.0 * mc.sigma + 1e-15) << "s=" << c.s << " r=" << c.r;
    EXPECT_NEAR(v, composite_reference(x, y, z, c.r, reg), 1e-11 * sphere_volume(c.r)) << "s=" << c.s;
  }
}

TEST(SphereVolumeInRegion, SweepAcrossTheWallAgreesWithFineCompositeRule) {
  // Every relation of a sphere to the wall, including near-tangency (s = R +- r +- tiny).
  const double r = 150e-6, radius = 2.1e-3;
  const CylinderRegion reg{radius, -1.0, 1.0};
  for (double s = radius - r - 1e-9; s <= radius + r + 1e-9; s += r / 37.0) {
    const double ref = composite_reference(s, 0.0, 0.0, r, reg);
    EXPECT_NEAR(sphere_volume_in_region(s, 0.0, 0.0, r, reg), ref, 1e-12 * sphere_volume(r)) << s;
  }
  // Tangent from inside and from outside.
  EXPECT_NEAR(sphere_volume_in_region(radius - r, 0.0, 0.0, r, reg), sphere_volume(r), 1e-24);
  EXPECT_EQ(sphere_volume_in_region(radius + r, 0.0, 0.0, r, reg), 0.0);
}

TEST(SphereVolumeInRegion, CentreOnAVeryWideWallIsHalfTheSphere) {
  // As R / r -> inf the wall is a plane through the centre: V -> 2 pi r^3 / 3, with a curvature
  // correction of order r / R.
  const double r = 1.0, radius = 1e5;
  const CylinderRegion reg{radius, -2.0, 2.0};
  EXPECT_NEAR(sphere_volume_in_region(radius, 0.0, 0.0, r, reg) / (0.5 * sphere_volume(r)), 1.0, 1e-4);
}

TEST(SphereVolumeInRegion, IsAdditiveOverAdjacentRegions) {
  const double x = 0.95, y = 0.1, z = 0.02, r = 0.3;
  const CylinderRegion whole{1.0, -0.2, 0.25};
  const CylinderRegion lower{1.0, -0.2, 0.07}, upper{1.0, 0.07, 0.25};
  EXPECT_NEAR(sphere_volume_in_region(x, y, z, r, lower) + sphere_volume_in_region(x, y, z, r, upper),
              sphere_volume_in_region(x, y, z, r, whole), 1e-13 * sphere_volume(r));
  // Inner cylinder + annulus (difference of two cylinders) + outside = the slab total.
  const CylinderRegion wide{50.0, -0.2, 0.25};
  const double slab = sphere_volume_in_region(x, y, z, r, wide);
  const double inner = sphere_volume_in_region(x, y, z, r, whole);
  const CylinderRegion bigger{1.1, -0.2, 0.25};
  const double annulus = sphere_volume_in_region(x, y, z, r, bigger) - inner;
  EXPECT_GT(annulus, 0.0);
  EXPECT_LE(inner + annulus, slab + 1e-15);
}

// A lattice of spheres; `basis` in units of the cubic cell a.
std::vector<std::array<double, 3>> lattice(double a, int n, const std::vector<std::array<double, 3>>& basis,
                                           double ox, double oy) {
  std::vector<std::array<double, 3>> p;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = 0; k < 2 * n; ++k)
        for (const auto& b : basis) p.push_back({(i + b[0]) * a + ox, (j + b[1]) * a + oy, (k + b[2]) * a});
  return p;
}

double lattice_fraction(double a, double r, const std::vector<std::array<double, 3>>& basis, double radius) {
  // Average over a few lateral offsets of the lattice against the cylinder: the z extent is an
  // integer number of cells, so only the lateral boundary (order perimeter / area) perturbs phi.
  double sum = 0.0;
  const double offsets[][2] = {{0.0, 0.0}, {0.31, 0.17}, {0.77, 0.52}, {0.13, 0.91}};
  for (const auto& o : offsets) {
    const auto pts = lattice(a, 16, basis, o[0] * a, o[1] * a);
    std::vector<double> x, y, z, rr;
    for (const auto& q : pts) {
      x.push_back(q[0]);
      y.push_back(q[1]);
      z.push_back(q[2]);
      rr.push_back(r);
    }
    const CylinderRegion reg{radius, 8.0 * a + 0.123 * a, 18.0 * a + 0.123 * a};
    sum += packing_fraction_in_region({x, y, z, rr}, reg);
  }
  return sum / 4.0;
}

TEST(PackingFraction, SimpleCubicLatticeIsPiOverSix) {
  const double a = 2.0;  // spheres of radius 1 touching
  EXPECT_NEAR(lattice_fraction(a, 1.0, {{0, 0, 0}}, 12.0 * a), cPi / 6.0, 2e-3);
}

TEST(PackingFraction, FccLatticeIsPiOverThreeRootTwo) {
  const double a = 2.0 * std::sqrt(2.0);  // nearest neighbours at a / sqrt 2 = 2 r, r = 1
  const double phi = lattice_fraction(a, 1.0, {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, 10.0 * a);
  EXPECT_NEAR(phi, cPi / (3.0 * std::sqrt(2.0)), 2e-3);
}

TEST(PackingFraction, RejectsAnEmptyRegion) {
  const std::vector<double> v{0.0};
  const std::vector<double> r{1.0};
  EXPECT_THROW((void)packing_fraction_in_region({v, v, v, r}, CylinderRegion{1.0, 0.5, 0.5}), InputError);
  EXPECT_THROW((void)packing_fraction_in_region({v, v, v, r}, CylinderRegion{0.0, 0.0, 1.0}), InputError);
}

TEST(SlabPackingFractions, PaperPositionsOnASimpleCubicColumn) {
  // A simple cubic block 30 mm high; slabs 2 cells thick at A, B, C see pi/6 up to the lateral
  // boundary effect; a slab through the floor is rejected naming it.
  const double a = 1e-3, r = 0.5e-3;
  std::vector<double> x, y, z, rr;
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j)
      for (int k = 0; k < 30; ++k) {
        x.push_back(i * a + 0.37 * a);
        y.push_back(j * a + 0.21 * a);
        z.push_back(r + k * a);
        rr.push_back(r);
      }
  const auto slabs = paper_positions_abc(2.0 * a);
  const auto res = slab_packing_fractions({x, y, z, rr}, slabs, 0.0, 9.0 * a);
  ASSERT_EQ(res.size(), 3u);
  EXPECT_DOUBLE_EQ(res[1].region.z_lo_m, 13e-3);
  EXPECT_DOUBLE_EQ(res[1].region.z_hi_m, 15e-3);
  for (const auto& s : res) EXPECT_NEAR(s.packing_fraction, cPi / 6.0, 4e-3);
  const SlabSpec bad[] = {{0.5e-3, 2e-3}};
  try {
    (void)slab_packing_fractions({x, y, z, rr}, bad, 0.0, 9.0 * a);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "slabs[0]");
  }
}

TEST(BedHeights, FlatLayerReadsItsTopAndEq8GivesTheSolidFraction) {
  // One layer of spheres on a square grid inside a cylinder: every gauge reading is the sphere
  // top, and Eq. 8 gives V_p / (pi R^2 H).
  const double r = 0.25e-3, rc = 3e-3;
  std::vector<double> x, y, z, rr, m;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) {
      const double px = i * 2 * r, py = j * 2 * r;
      if (std::hypot(px, py) > rc - r) continue;
      x.push_back(px);
      y.push_back(py);
      z.push_back(r);
      rr.push_back(r);
      m.push_back(7980.0 * sphere_volume(r));
    }
  BedHeightProbe probe{rc, 0.0, 1.2 * r};
  const auto h = bed_heights({x, y, z, rr}, probe);
  ASSERT_EQ(h.size(), 10u);
  for (double v : h) EXPECT_NEAR(v, 2 * r, 1e-4 * r);
  const BulkDensityResult b = bulk_density_eq8({x, y, z, rr}, m, probe);
  const double vp = static_cast<double>(x.size()) * sphere_volume(r);
  EXPECT_NEAR(b.packing_density, vp / (cPi * rc * rc * b.mean_height_m), 1e-12);
  EXPECT_NEAR(b.particle_density_kg_m3, 7980.0, 1e-9);
  // A gauge over an empty spot reads 0; one over a shoulder reads below the top.
  const std::vector<double> x1{0.0}, y1{rc - 1.5 * r}, z1{r}, r1{r};
  BedHeightProbe p1{rc, 0.0, 0.5 * r, 4, cPi / 2.0};   // first reading at the +y wall
  const auto h1 = bed_heights({x1, y1, z1, r1}, p1);
  EXPECT_NEAR(h1[0], r + std::sqrt(r * r - r * r / 4.0), 1e-12);  // gauge edge r/2 off the centre
  EXPECT_EQ(h1[2], 0.0);
}

TEST(Coordination, FromPositionsOnLatticesAndFromAContactList) {
  // Simple cubic of touching spheres: an interior particle has 6 neighbours; FCC: 12.
  const auto count_interior = [](const std::vector<std::array<double, 3>>& pts, double r, double radius, double lo,
                                 double hi) {
    std::vector<double> x, y, z, rr;
    for (const auto& q : pts) {
      x.push_back(q[0]);
      y.push_back(q[1]);
      z.push_back(q[2]);
      rr.push_back(r);
    }
    const SphereSpan s{x, y, z, rr};
    const auto c = contacts_from_positions(s, 1e-9);
    return coordination_number_in_region(s, c, CylinderRegion{radius, lo, hi});
  };
  EXPECT_DOUBLE_EQ(count_interior(lattice(2.0, 4, {{0, 0, 0}}, 0, 0), 1.0, 5.0, 3.0, 6.0), 6.0);
  const double a = 2.0 * std::sqrt(2.0);
  EXPECT_DOUBLE_EQ(count_interior(lattice(a, 4, {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, 0, 0),
                                  1.0, 2.0 * a, 2.0 * a, 5.0 * a),
                   12.0);
  // With a gap tolerance below the gap, separated spheres do not count.
  const std::vector<double> x{0.0, 2.1}, y{0.0, 0.0}, z{0.0, 0.0}, r{1.0, 1.0};
  EXPECT_TRUE(contacts_from_positions({x, y, z, r}, 0.05).empty());
  EXPECT_EQ(contacts_from_positions({x, y, z, r}, 0.2).size(), 1u);
  const std::pair<std::uint32_t, std::uint32_t> pairs[] = {{0, 1}, {1, 2}, {2, 3}};
  EXPECT_DOUBLE_EQ(coordination_number(pairs, 4), 1.5);
  EXPECT_THROW((void)coordination_number(pairs, 3), InputError);
}

TEST(KineticEnergy, TranslationalAndRotational) {
  const std::vector<double> m{2.0, 3.0}, r{0.5, 1.0}, vx{1.0, 0.0}, vy{0.0, 2.0}, vz{0.0, 0.0};
  EXPECT_DOUBLE_EQ(translational_kinetic_energy(m, vx, vy, vz), 0.5 * 2 * 1 + 0.5 * 3 * 4);
  // 1/2 (2/5 m r^2) w^2
  EXPECT_DOUBLE_EQ(rotational_kinetic_energy(m, r, vx, vy, vz), 0.5 * 0.4 * 2 * 0.25 * 1 + 0.5 * 0.4 * 3 * 1 * 4);
}

}  // namespace
}  // namespace rigtwin::sim
