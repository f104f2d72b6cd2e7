// LAMMPS-style data files and text dumps (sim/data_file.hpp, sim/dump_file.hpp), against a file
// made by shared/peers/gen_init.py (N = 1500, Gaussian, D = 4.5 mm, seed 12345; the generator
// reproduces the md5 table of shared/peers/README.md for N = 5000 and 10000) and its dump, whose
// peers/phi.py value was computed by tests/sim/data/make_expected.py.
#include "rigtwin/sim/data_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/dump_file.hpp"
#include "rigtwin/sim/measure.hpp"
#include "test_data.hpp"

namespace rigtwin::sim {
namespace {

using test::cData;

std::string error_where(const std::string& text) {
  try {
    (void)parse_data_file(text, "scene.data");
  } catch (const InputError& e) {
    return e.where() + " | " + e.what();
  }
  return "no error";
}

TEST(DataFile, ReadsTheGenInitFile) {
  const DataFile d = read_data_file(cData / "gauss_n1500_dc4p5mm.data");
  ASSERT_EQ(d.size(), 1500u);
  EXPECT_EQ(d.atom_types, 1u);
  EXPECT_EQ(d.title.rfind("S1 initial state: N=1500 psd=gauss", 0), 0u);
  EXPECT_DOUBLE_EQ(d.z_bounds_m[0], -0.002);
  EXPECT_DOUBLE_EQ(d.z_bounds_m[1], 0.0066878807);
  EXPECT_EQ(d.id.front(), 1);
  EXPECT_DOUBLE_EQ(d.diameter_m.front(), 0.000296285976);
  EXPECT_DOUBLE_EQ(d.x_m.front(), -0.00148245084868);
  EXPECT_EQ(d.id.back(), 1500);
  EXPECT_DOUBLE_EQ(d.z_m.back(), 0.00358896630749);
  EXPECT_FALSE(d.has_velocities);
  // Sums computed by python over the same file.
  double sd = 0.0, vs = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    sd += d.diameter_m[i];
    vs += std::numbers::pi / 6.0 * std::pow(d.diameter_m[i], 3);
    EXPECT_EQ(d.density_kg_m3[i], 7980.0);
  }
  EXPECT_NEAR(sd, 0.4513685808049995, 1e-15);
  EXPECT_NEAR(vs / 2.1999402022399452e-08, 1.0, 1e-13);
}

TEST(DataFile, WriteThenReadIsExact) {
  DataFile d = read_data_file(cData / "gauss_n1500_dc4p5mm.data");
  d.has_velocities = true;
  for (std::size_t i = 0; i < d.size(); ++i) {
    d.vx_m_s[i] = 1.0 / 3.0 * static_cast<double>(i);
    d.wz_rad_s[i] = -std::sqrt(2.0) * static_cast<double>(i);
  }
  const auto path = std::filesystem::temp_directory_path() / ("rigtwin-df-" + std::to_string(::getpid()) + ".data");
  write_data_file(path, d);
  const DataFile e = read_data_file(path);
  std::filesystem::remove(path);
  ASSERT_EQ(e.size(), d.size());
  EXPECT_TRUE(e.has_velocities);
  EXPECT_EQ(e.x_m, d.x_m);
  EXPECT_EQ(e.z_m, d.z_m);
  EXPECT_EQ(e.diameter_m, d.diameter_m);
  EXPECT_EQ(e.vx_m_s, d.vx_m_s);
  EXPECT_EQ(e.wz_rad_s, d.wz_rad_s);
  EXPECT_EQ(e.x_bounds_m, d.x_bounds_m);
}

TEST(DataFile, ErrorsNameTheFileAndLine) {
  const std::string head = "title\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n";
  EXPECT_EQ(error_where(head + "1 1 1e-4 7980 0.1 0.1 0.1\n2 1 1e-4 7980 0.2 0.2\n").substr(0, 15), "scene.data:13 |");
  EXPECT_NE(error_where(head + "1 1 1e-4 7980 0.1 0.1 0.1\n2 1 1e-4 7980 0.2 0.2\n").find("7 columns"), std::string::npos);
  EXPECT_EQ(error_where(head + "1 1 -1e-4 7980 0.1 0.1 0.1\n2 1 1e-4 7980 0.2 0.2 0.2\n").substr(0, 15), "scene.data:12 |");
  EXPECT_NE(error_where(head + "1 1 1e-4 7980 0.1 0.1 0.1\n2 1 1e-4 79x0 0.2 0.2 0.2\n").find("'79x0'"), std::string::npos);
  EXPECT_NE(error_where(head + "1 2 1e-4 7980 0.1 0.1 0.1\n2 1 1e-4 7980 0.2 0.2 0.2\n").find("type must be in 1..1"), std::string::npos);
  EXPECT_NE(error_where(head + "1 1 1e-4 7980 0.1 0.1 0.1\n").find("file ended"), std::string::npos);
  EXPECT_NE(error_where(head + "1 1 1e-4 7980 0.1 0.1 0.1\n1 1 1e-4 7980 0.2 0.2 0.2\n").find("duplicate atom id 1"), std::string::npos);
  EXPECT_NE(error_where(head + "1 1 1e-4 7980 0 0 0 0 0 1\n2 1 1e-4 7980 0.2 0.2 0.2\n").find("image flags"), std::string::npos);
  EXPECT_EQ(error_where("title\n\n2 atoms\nBonds\n").substr(0, 14), "scene.data:4 |");
  EXPECT_NE(error_where("title\n\n1 atom types\n").find("no 'N atoms'"), std::string::npos);
  EXPECT_THROW((void)read_data_file("/nonexistent/none.data"), InputError);
}

TEST(DataFile, ReadsAVelocitiesSectionById) {
  const std::string text =
      "t\n2 atoms\n1 atom types\n-1 1 xlo xhi\n-1 1 ylo yhi\n-1 1 zlo zhi\nAtoms # sphere\n\n"
      "7 1 1e-4 7980 0.1 0.1 0.1\n3 1 2e-4 7980 0.2 0.2 0.2\n\nVelocities\n\n3 1 2 3 4 5 6\n7 -1 -2 -3 0 0 0.5\n";
  const DataFile d = parse_data_file(text, "v.data");
  ASSERT_TRUE(d.has_velocities);
  EXPECT_EQ(d.vx_m_s[0], -1.0);
  EXPECT_EQ(d.wz_rad_s[0], 0.5);
  EXPECT_EQ(d.vz_m_s[1], 3.0);
  EXPECT_EQ(d.wx_rad_s[1], 4.0);
}

TEST(Dump, WriterOutputIsReadBackAndMatchesTheDataFile) {
  const DataFile d = read_data_file(cData / "gauss_n1500_dc4p5mm.data");
  DumpFrame f;
  f.timestep = 42;
  f.box_m = {d.x_bounds_m, d.y_bounds_m, d.z_bounds_m};
  for (std::size_t i = 0; i < d.size(); ++i) {
    f.id.push_back(d.id[i]);
    f.type.push_back(d.type[i]);
    f.radius_m.push_back(0.5 * d.diameter_m[i]);
    f.x_m.push_back(d.x_m[i]);
    f.y_m.push_back(d.y_m[i]);
    f.z_m.push_back(d.z_m[i]);
    f.vz_m_s.push_back(-0.25 * static_cast<double>(i));
    f.vx_m_s.push_back(0.0);
    f.vy_m_s.push_back(0.0);
  }
  f.has_velocities = true;
  const auto path = std::filesystem::temp_directory_path() / ("rigtwin-dump-" + std::to_string(::getpid()) + ".dump");
  {
    DumpWriter w(path);
    w.write(f);
    f.timestep = 43;
    w.write(f);
  }
  const DumpFrame g = read_last_dump_frame(path);
  std::filesystem::remove(path);
  EXPECT_EQ(g.timestep, 43);
  EXPECT_EQ(g.radius_m, f.radius_m);
  EXPECT_EQ(g.z_m, f.z_m);
  EXPECT_EQ(g.vz_m_s, f.vz_m_s);
  EXPECT_EQ(g.id, f.id);
}

TEST(Dump, PeerMeasureReproducesPhiPy) {
  // peers/phi.py on gauss_n1500_dc4p5mm.dump with --Rc 2.25e-3 --d 300e-6 (48-point Gauss-Legendre
  // without breakpoints): phi = 0.32854792694258417, z_surf = 0.0045290505677299999.
  const DumpFrame f = read_last_dump_frame(cData / "gauss_n1500_dc4p5mm.dump");
  ASSERT_EQ(f.size(), 1500u);
  const PeerRegionResult r = peer_packing_fraction({f.x_m, f.y_m, f.z_m, f.radius_m}, 2.25e-3, 0.0, 300e-6);
  EXPECT_DOUBLE_EQ(r.surface_z_m, 0.0045290505677299999);
  EXPECT_DOUBLE_EQ(r.region.radius_m, 0.7 * 2.25e-3);
  EXPECT_NEAR(r.packing_fraction, 0.32854792694258417, 2e-7);  // phi.py's own quadrature error
  EXPECT_NEAR(r.centre_count_fraction, 0.3277, 5e-5);           // phi.py prints 4 decimals
  EXPECT_NEAR(r.bulk_fraction, 0.3054, 5e-5);
}

TEST(Dump, ErrorsNameTheLine) {
  try {
    (void)parse_dump("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                     "ITEM: ATOMS id type radius x y z\n1 1 1e-4 0.5 0.5\n",
                     "a.dump");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "a.dump:10");
  }
  EXPECT_THROW((void)parse_dump("nothing here\n", "b.dump"), InputError);
}

}  // namespace
}  // namespace rigtwin::sim
