// VTK XML output (sim/vtk_xml.hpp, sim/src/vtk_frames.hpp; issue 19): the .vtp files are read
// back here by a minimal reader of the appended raw format (VTK file formats, "XML File Formats":
// UInt64 block header = byte count, offsets from the byte after '_'), so what ParaView reads is
// checked value for value; the .pvd collections carry the simulated time of every frame; the
// container is written where it moves and named again where it does not; the legacy format stays
// available by `output.vtk_format`; LAMMPS dumps carry ITEM: TIME; a collection that cannot be
// written names its path.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine_test_util.hpp"
#include "test_data.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/dump_file.hpp"
#include "rigtwin/sim/scene.hpp"
#include "rigtwin/sim/vtk_xml.hpp"

namespace rigtwin::sim {
namespace {

namespace fs = std::filesystem;

struct VtpTempDir {
  fs::path path = fs::temp_directory_path() / ("rigtwin-vtp-" + std::to_string(::getpid()));
  VtpTempDir() { fs::create_directories(path); }
  ~VtpTempDir() { fs::remove_all(path); }
};

std::string slurp_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The XML head and the appended bytes of a .vtp; arrays by Name (points: "Points").
struct Vtp {
  std::string head, data;
  explicit Vtp(const fs::path& p) {
    const std::string all = slurp_file(p);
    const std::string mark = "<AppendedData encoding=\"raw\">\n_";
    const auto at = all.find(mark);
    EXPECT_NE(at, std::string::npos) << p;
    head = all.substr(0, at);
    data = all.substr(at + mark.size());
  }
  // (No std::regex: GCC 12's -O2 ASan build warns inside it, maybe-uninitialized, under -Werror.)
  [[nodiscard]] std::string attr(const std::string& element, const std::string& name) const {
    const auto at = head.find("<" + element);
    if (at == std::string::npos) return {};
    const auto end = head.find('>', at);
    const auto a = head.find(" " + name + "=\"", at);
    if (a == std::string::npos || a > end) return {};
    const auto v = a + name.size() + 3;
    return head.substr(v, head.find('"', v) - v);
  }
  template <class T>
  [[nodiscard]] std::vector<T> array(const std::string& name) const {
    const std::string key = name == "Points" ? "<Points>\n<DataArray" : "Name=\"" + name + "\"";
    const auto at = head.find(key);
    EXPECT_NE(at, std::string::npos) << name;
    const auto off_at = head.find("offset=\"", at);
    const std::uint64_t off = std::stoull(head.substr(off_at + 8));
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, data.data() + off, sizeof bytes);
    std::vector<T> out(bytes / sizeof(T));
    std::memcpy(out.data(), data.data() + off + sizeof bytes, bytes);
    return out;
  }
};

/// (timestep, file) of a .pvd, in order.
std::vector<std::pair<double, std::string>> pvd_entries(const fs::path& p) {
  const std::string text = slurp_file(p);
  const std::string ts = "<DataSet timestep=\"", fl = "\" group=\"\" part=\"0\" file=\"";
  std::vector<std::pair<double, std::string>> out;
  for (auto at = text.find(ts); at != std::string::npos; at = text.find(ts, at + 1)) {
    const auto t0 = at + ts.size();
    const auto f = text.find(fl, t0);
    EXPECT_NE(f, std::string::npos) << text.substr(at, 80);
    if (f == std::string::npos) break;
    const auto f0 = f + fl.size();
    out.emplace_back(std::stod(text.substr(t0, f - t0)), text.substr(f0, text.find('"', f0) - f0));
  }
  return out;
}

/// A bed of `count` 300 um spheres dropped in a 3 mm container; stages and output follow.
std::string small_scene(int count) {
  return R"(
[scene]
name = "frames"
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
restitution = 0.5
friction = 0.3
[time_step]
fixed_s = 2e-6
[container]
diameter_m = 3e-3
height_m = 10e-3
[particles]
count = )" + std::to_string(count) + R"(
[particles.psd]
kind = "mono"
diameter_m = 300e-6
[insertion]
method = "random"
seed = 5
solid_fraction = 0.1
)";
}

TEST(VtkXml, ParticlesReadBackValueForValue) {
  ParticleStore p;
  p.add(test::sphere(7, {1e-3, 2e-3, 3e-3}, {0.1, -0.2, 0.3}, 100e-6));
  p.add(test::sphere(3, {-1e-3, 0.5e-3, 0.25e-3}, {0.0, 0.0, -1.5}, 150e-6));
  p.add(test::sphere(11, {0.0, 0.0, 5e-3}, {2.0, 1.0, 0.0}, 120e-6));
  p.angular_velocities()[1] = {10.0, -20.0, 30.0};
  VtpTempDir dir;
  const fs::path f = dir.path / "p.vtp";
  write_vtp_particles(f, p, 0.0123456789);
  const Vtp v(f);
  EXPECT_EQ(v.attr("VTKFile", "type"), "PolyData");
  EXPECT_EQ(v.attr("VTKFile", "byte_order"), "LittleEndian");
  EXPECT_EQ(v.attr("Piece", "NumberOfPoints"), "3");
  EXPECT_EQ(v.attr("Piece", "NumberOfVerts"), "3");
  EXPECT_EQ(v.array<double>("TimeValue"), std::vector<double>{0.0123456789});
  const auto x = v.array<double>("Points");
  const auto r = v.array<double>("radius");
  const auto vel = v.array<double>("velocity");
  const auto w = v.array<double>("angular_velocity");
  const auto id = v.array<std::int64_t>("id");
  const auto type = v.array<std::int32_t>("type");
  ASSERT_EQ(x.size(), 9u);
  ASSERT_EQ(r.size(), 3u);
  ASSERT_EQ(id.size(), 3u);
  ASSERT_EQ(type.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(x[3 * i], p.positions()[i].x);
    EXPECT_EQ(x[3 * i + 2], p.positions()[i].z);
    EXPECT_EQ(r[i], p.radii()[i]);
    EXPECT_EQ(vel[3 * i + 1], p.velocities()[i].y);
    EXPECT_EQ(w[3 * i + 2], p.angular_velocities()[i].z);
    EXPECT_EQ(id[i], p.ids()[i]);
    EXPECT_EQ(type[i], static_cast<std::int32_t>(p.types()[i]));
  }
  EXPECT_EQ(v.array<std::int64_t>("connectivity"), (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(v.array<std::int64_t>("offsets"), (std::vector<std::int64_t>{1, 2, 3}));
}

TEST(VtkXml, ContainerSideAndFloorMoveEachWithItsWall) {
  VtpTempDir dir;
  ContainerShape c{1e-3, 0.0, 4e-3, true, {0.1e-3, 0.0, 0.2e-3}, {0.0, 0.0, 0.05e-3}, 12};
  write_vtp_container(dir.path / "c.vtp", c, 0.5);
  const Vtp v(dir.path / "c.vtp");
  EXPECT_EQ(v.attr("Piece", "NumberOfPoints"), "36");  // two side rings and the floor's
  EXPECT_EQ(v.attr("Piece", "NumberOfPolys"), "14");   // 12 quads, floor, lid
  const auto x = v.array<double>("Points");
  EXPECT_DOUBLE_EQ(x[0], 1e-3 + 0.1e-3);    // side ring at angle 0, shifted by the side's dx
  EXPECT_DOUBLE_EQ(x[2], 0.2e-3);           // at the floor's height plus the side's dz
  EXPECT_DOUBLE_EQ(x[3 * 12 + 2], 4.2e-3);  // top ring
  EXPECT_DOUBLE_EQ(x[3 * 24 + 0], 1e-3);    // floor ring: the floor's own displacement
  EXPECT_DOUBLE_EQ(x[3 * 24 + 2], 0.05e-3);
  const auto offs = v.array<std::int64_t>("offsets");
  ASSERT_EQ(offs.size(), 14u);
  EXPECT_EQ(offs.back(), 12 * 4 + 12 + 12);
}

// A vibrated run with frames: particles.pvd has one entry per frame with its simulated time plus
// the final state, the container moved so it has several files, and in the rest after it the
// container stands still and one file is named again.
TEST(VtkXml, RunFramesCarryTheSimulatedTimeAndTheMovingContainer) {
  const std::string scene = small_scene(40) + R"(
[[stages]]
kind = "vibrate"
cycles = 1
check_interval_s = 1e-3
[stages.motion.z]
law = "sine"
amplitude_m = 1e-4
frequency_hz = 100
[[stages]]
kind = "rest"
max_time_s = 0.004
check_interval_s = 1e-3
[output]
vtk_interval_s = 1e-3
dump_interval_s = 2e-3
)";
  const SceneSpec s = parse_scene(scene, "frames.toml", test::cData);
  VtpTempDir dir;
  const RunReport r = run_scene(s, RunOptions{dir.path, 1});
  const auto parts = pvd_entries(dir.path / "particles.pvd");
  const auto cont = pvd_entries(dir.path / "container.pvd");
  ASSERT_GE(parts.size(), 12u);  // 0.014 s at 1 ms, and the final state
  ASSERT_EQ(cont.size(), parts.size());
  for (std::size_t k = 1; k < parts.size(); ++k) {
    EXPECT_GT(parts[k].first, parts[k - 1].first) << k;
    EXPECT_EQ(cont[k].first, parts[k].first) << k;
  }
  EXPECT_NEAR(parts.back().first, r.stages.back().end_time_s, 1e-12);
  EXPECT_EQ(parts.back().second, "particles_final.vtp");
  for (const auto& [t, file] : parts) {
    ASSERT_TRUE(fs::is_regular_file(dir.path / file)) << file;
    EXPECT_EQ(Vtp(dir.path / file).array<double>("TimeValue"), std::vector<double>{t}) << file;
  }
  std::set<std::string> vibrating, resting;
  for (const auto& [t, file] : cont) (t < r.stages[0].end_time_s - 1e-9 ? vibrating : resting).insert(file);
  EXPECT_GE(vibrating.size(), 5u);  // the container moved between frames: a file per frame
  EXPECT_LE(resting.size(), 3u);    // at rest: one file named again (then the final one)
  // The dump frames carry their time (ITEM: TIME, as LAMMPS' dump_modify time yes).
  const std::string dump = slurp_file(dir.path / "dump.lammpstrj");
  EXPECT_EQ(dump.rfind("ITEM: TIME\n", 0), 0u) << dump.substr(0, 40);
  const auto frames = parse_dump(dump, "dump.lammpstrj");
  ASSERT_GE(frames.size(), 2u);
  ASSERT_TRUE(frames.back().time_s.has_value());
  EXPECT_NEAR(*frames.back().time_s, r.stages.back().end_time_s, 1e-12);
  EXPECT_FALSE(fs::exists(dir.path / "particles_final.vtk"));
}

TEST(VtkXml, LegacyFormatByKeyWritesVtkAndNoCollection) {
  const std::string scene = small_scene(10) + R"(
[[stages]]
kind = "rest"
max_time_s = 0.002
[output]
vtk_interval_s = 1e-3
vtk_format = "legacy"
)";
  VtpTempDir dir;
  (void)run_scene(parse_scene(scene, "legacy.toml", test::cData), RunOptions{dir.path, 1});
  EXPECT_TRUE(fs::is_regular_file(dir.path / "particles_final.vtk"));
  EXPECT_TRUE(fs::is_regular_file(dir.path / "container_final.vtk"));
  EXPECT_FALSE(fs::exists(dir.path / "particles.pvd"));
  EXPECT_EQ(slurp_file(dir.path / "particles_final.vtk").rfind("# vtk DataFile Version 3.0", 0), 0u);
  // An unknown format names the key and what it accepts.
  std::string bad = scene;
  bad.replace(bad.find("vtk_format = \"legacy\""), 22, "vtk_format = \"png\"");
  try {
    (void)parse_scene(bad, "bad.toml", test::cData);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vtk_format"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("legacy"), std::string::npos) << e.what();
  }
}

// A collection that cannot be written (here its name is taken by a folder, which stops root too)
// names its path; the frames written before are kept.
TEST(VtkXml, UnwritableCollectionNamesItsPath) {
  VtpTempDir dir;
  fs::create_directories(dir.path / "particles.pvd");
  PvdCollection pvd(dir.path / "particles.pvd");
  try {
    pvd.add(0.1, dir.path / "particles_000000001.vtp");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path / "particles.pvd").string()), std::string::npos) << e.what();
  }
}

TEST(DumpFile, TimeItemIsOptionalAndRoundTrips) {
  const std::string with_time =
      "ITEM: TIME\n0.25\nITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
      "ITEM: ATOMS id type radius x y z\n1 1 0.1 0.5 0.5 0.5\n"
      "ITEM: TIMESTEP\n20\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
      "ITEM: ATOMS id type radius x y z\n1 1 0.1 0.5 0.5 0.4\n";
  const auto f = parse_dump(with_time, "t.lammpstrj");
  ASSERT_EQ(f.size(), 2u);
  ASSERT_TRUE(f[0].time_s.has_value());
  EXPECT_DOUBLE_EQ(*f[0].time_s, 0.25);
  EXPECT_EQ(f[0].timestep, 10);
  EXPECT_FALSE(f[1].time_s.has_value());
  try {
    (void)parse_dump("ITEM: TIME\nsoon\n", "bad.lammpstrj");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "bad.lammpstrj:2");
  }
}

}  // namespace
}  // namespace rigtwin::sim
