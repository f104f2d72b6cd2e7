// The scene writer (sim/scene_writer.hpp): parse_scene(write_scene(s, base)) == s for every
// example scene, every scene under tests/sim/data and specs built here that use every option;
// the written text is a fixed point; doubles come back bit for bit; the text of an invalid spec
// is refused by parse_scene naming the field.
#include "rigtwin/sim/scene_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rigtwin/model/error.hpp"
#include "test_data.hpp"

namespace rigtwin::sim {
namespace {

using test::cData;
using test::cExamples;
const std::filesystem::path cDataFile = cData / "gauss_n1500_dc4p5mm.data";

// The first line where two texts differ, for failure messages.
std::string first_difference(const std::string& inA, const std::string& inB) {
  std::istringstream a(inA), b(inB);
  std::string la, lb;
  for (int n = 1;; ++n) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "texts equal (a field the writer does not write differs)";
    if (la != lb || ga != gb) return "line " + std::to_string(n) + ": '" + la + "' vs '" + lb + "'";
  }
}

// Field by field, so a failure says which part differs.
void expect_same(const SceneSpec& inGot, const SceneSpec& inWant, const std::filesystem::path& inBase) {
  EXPECT_EQ(inGot.file, inWant.file);
  EXPECT_EQ(inGot.name, inWant.name);
  EXPECT_EQ(inGot.description, inWant.description);
  EXPECT_TRUE(inGot.materials == inWant.materials) << "materials";
  EXPECT_TRUE(inGot.wall_material == inWant.wall_material) << "wall_material";
  EXPECT_TRUE(inGot.mixing == inWant.mixing) << "mixing";
  EXPECT_TRUE(inGot.contact == inWant.contact) << "contact";
  EXPECT_TRUE(inGot.time_step == inWant.time_step) << "time_step";
  EXPECT_EQ(inGot.skin_m, inWant.skin_m);
  EXPECT_TRUE(inGot.gravity_m_s2 == inWant.gravity_m_s2) << "gravity_m_s2";
  EXPECT_EQ(inGot.threads, inWant.threads);
  EXPECT_EQ(inGot.reorder_every_steps, inWant.reorder_every_steps);
  EXPECT_TRUE(inGot.stability == inWant.stability) << "stability";
  EXPECT_TRUE(inGot.particles == inWant.particles) << "particles";
  EXPECT_TRUE(inGot.insertion == inWant.insertion) << "insertion (path " << inGot.insertion.path << " vs " << inWant.insertion.path << ")";
  EXPECT_TRUE(inGot.container == inWant.container) << "container";
  ASSERT_EQ(inGot.stages.size(), inWant.stages.size());
  for (std::size_t k = 0; k < inGot.stages.size(); ++k) {
    EXPECT_TRUE(inGot.stages[k].motion == inWant.stages[k].motion) << "stages[" << k << "].motion";
    EXPECT_TRUE(inGot.stages[k] == inWant.stages[k]) << "stages[" << k << "]";
  }
  EXPECT_TRUE(inGot.measure == inWant.measure) << "measure";
  EXPECT_TRUE(inGot.output == inWant.output) << "output";
  EXPECT_TRUE(inGot == inWant) << first_difference(write_scene(inGot, inBase), write_scene(inWant, inBase));
}

// write -> parse gives the spec back, and writing that gives the same text again.
void expect_round_trip(const SceneSpec& inSpec, const std::filesystem::path& inBase) {
  const std::string text = write_scene(inSpec, inBase);
  SceneSpec back;
  try {
    back = parse_scene(text, inSpec.file.string(), inBase);
  } catch (const InputError& e) {
    FAIL() << e.what() << "\n" << text;
  }
  expect_same(back, inSpec, inBase);
  EXPECT_EQ(write_scene(back, inBase), text);
}

std::vector<std::filesystem::path> scenes_in(const std::filesystem::path& inDir) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(inDir)) {
    if (e.is_regular_file() && e.path().extension() == ".toml") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void round_trip_files(const std::filesystem::path& inDir, std::size_t inAtLeast) {
  const auto files = scenes_in(inDir);
  EXPECT_GE(files.size(), inAtLeast) << inDir;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const SceneSpec s = load_scene(f);
    expect_round_trip(s, f.parent_path());
  }
}

TEST(SceneWriter, ExampleScenesRoundTrip) { round_trip_files(cExamples, 4); }
TEST(SceneWriter, TestDataScenesRoundTrip) { round_trip_files(cData, 2); }

// A valid spec as parse_scene leaves it: one material, a wall, random insertion, one settle stage.
SceneSpec base_spec() {
  SceneSpec s;
  s.file = "built.toml";
  s.name = "built";
  s.description = "a spec built in code";
  MaterialProps m;
  m.name = "m";
  m.youngs_modulus_pa = 5e7;
  m.density_kg_m3 = 7980.0;
  m.friction = 0.3;
  s.materials = {m};
  s.wall_material = m;
  s.wall_material.name = "steel wall";
  s.container.diameter_m = 6e-3;
  s.container.height_m = 20e-3;
  s.particles.psd = model::SizeDistribution::mono(300e-6);
  s.particles.count = 100;
  StageSpec st;
  st.name = "settle";
  st.max_time_s = 0.01;
  s.stages = {st};
  return s;
}

TEST(SceneWriter, EveryContactLawCombinationRoundTrips) {
  using N = NormalModel;
  using A = AdhesionModel;
  for (const N n : {N::hertz_brilliantov, N::hertz_mindlin_restitution, N::linear_spring_dashpot}) {
    for (const TangentialModel t : {TangentialModel::none, TangentialModel::mindlin_history}) {
      for (const RollingModel r : {RollingModel::none, RollingModel::cdt, RollingModel::epsd}) {
        for (const A a : {A::none, A::jkr, A::vdw, A::jkr_vdw, A::automatic}) {
          SceneSpec s = base_spec();
          s.contact = {n, t, r, a, 0.75, n == N::linear_spring_dashpot ? 1234.5 : 0.0, a == A::jkr, 0.2e-9, 3e-6, 0.02};
          SCOPED_TRACE(std::string(to_string(n)) + " " + std::string(to_string(a)));
          expect_round_trip(s, cData);
        }
      }
    }
  }
}

TEST(SceneWriter, EveryMixingRuleRoundTrips) {
  using R = MixingRule;
  for (const R r : {R::geometric, R::arithmetic, R::harmonic, R::min, R::max}) {
    SceneSpec s = base_spec();
    s.mixing = {r, r, r, r, r};
    expect_round_trip(s, cData);
    s.mixing.friction = r == R::max ? R::min : R::max;
    expect_round_trip(s, cData);
  }
}

TEST(SceneWriter, MaterialsWallAndEngineRoundTrip) {
  SceneSpec s = base_spec();
  MaterialProps g{"glass \"A\" \\ 10\xC2\xB5m\n2nd line", 6.3e10, 0.22, 2500.0, 0.9, 0.4, 0.01, 0.05, 0.25};
  s.materials.push_back(g);
  s.wall_material = g;
  s.wall_material.name = "wall";
  s.skin_m = 1.0 / 3.0 * 1e-4;
  s.gravity_m_s2 = {0.1, -0.2, -9.80665};
  s.threads = 3;
  s.reorder_every_steps = 17;
  s.stability = {0.35, 7, 12.5};
  s.particles.material = 1;
  s.particles.count = 0;
  s.particles.fill_mass_kg = 1e-4;
  s.particles.density_kg_m3 = 2400.0;
  expect_round_trip(s, cData);
}

TEST(SceneWriter, BothTimeStepModesRoundTripAndOnlyTheActiveOneIsWritten) {
  SceneSpec s = base_spec();
  s.time_step = {0.0, 0.15, 40.0, 0.7};
  expect_round_trip(s, cData);
  EXPECT_EQ(write_scene(s, cData).find("fixed_s"), std::string::npos);
  s.time_step = {2e-6, 0.2, 30.0, 1.0};  // the automatic keys stay at their defaults (exclusive)
  expect_round_trip(s, cData);
  const std::string text = write_scene(s, cData);
  EXPECT_NE(text.find("fixed_s = 2e-06\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("rayleigh_fraction"), std::string::npos) << text;
}

TEST(SceneWriter, ContainerLidAndMovingWallSubsetsRoundTrip) {
  const std::vector<std::vector<std::string>> subsets{
      {}, {"side"}, {"floor"}, {"lid"}, {"side", "floor"}, {"floor", "lid"}, {"side", "floor", "lid"}};
  for (const bool lid : {false, true}) {
    for (const auto& w : subsets) {
      SceneSpec s = base_spec();
      s.container = {4.5e-3, 12e-3, -1e-3, lid, w};
      expect_round_trip(s, cData);
    }
  }
}

TEST(SceneWriter, EveryPsdKindRoundTripsWithTheShortestCut) {
  using model::SizeDistribution;
  const std::vector<std::pair<SizeDistribution, std::string>> psds{
      {SizeDistribution::mono(3e-4), "diameter_m = 3e-04\n"},
      {SizeDistribution::gaussian(30e-6, 5e-6), "cut_sigmas = 3.0\n"},
      {SizeDistribution::gaussian(30e-6, 5e-6, 2.5), "cut_sigmas = 2.5\n"},
      {SizeDistribution::gaussian(30e-6, 12e-6, 3.0), "cut_sigmas = 3.0\n"},  // clipped at d = 0
      {SizeDistribution::gaussian(1e-4, 1.1e-5, std::sqrt(3.0)), "cut_sigmas = 1.73"},
      {SizeDistribution::lognormal(250e-6, 1.3), "cut_sigmas = 3.0\n"},
      {SizeDistribution::lognormal(250e-6, 1.3, 1.7), "cut_sigmas = 1.7\n"},
      {SizeDistribution::measured({1e-4, 2e-4, 3e-4}, {0.0, 40.0, 100.0}), "cumulative_percent = [0.0, 40.0, 100.0]\n"}};
  for (const auto& [psd, expect] : psds) {
    SceneSpec s = base_spec();
    s.particles.psd = psd;
    SCOPED_TRACE(expect);
    expect_round_trip(s, cData);
    EXPECT_NE(write_scene(s, cData).find(expect), std::string::npos) << write_scene(s, cData);
  }
}

// Sets cycles as parse_scene does: max_time_s = cycles / f, then cycles = max_time_s * f.
void set_cycles(StageSpec& ioS, double inCycles) {
  const double f = lowest_frequency_hz(ioS.motion);
  ioS.max_time_s = inCycles / f;
  ioS.cycles = ioS.max_time_s * f;
}

TEST(SceneWriter, EveryStageKindAndMotionLawRoundTrips) {
  SceneSpec s = base_spec();
  StageSpec settle;
  settle.name = "quiet";
  settle.max_time_s = 0.2;
  settle.min_time_s = 0.01;
  settle.kinetic_energy_below_j = 1e-11;
  settle.check_interval_s = 5e-3;
  settle.checkpoint = "settled.ckpt";
  StageSpec vib;
  vib.kind = StageSpec::Kind::vibrate;
  vib.name = "vibrate";
  vib.zero_velocities = true;
  vib.motion.axes = {SineMotion{2e-5, 45.0, 0.1 * 3.0, 1e-3, 0.01}, NoMotion{}, OneMinusCosMotion{1e-4, 30.0, 2e-3}};
  vib.density_tolerance = 1e-4;
  vib.density_window_cycles = 2.0;
  set_cycles(vib, 7.0);
  StageSpec vib_by_time = vib;
  vib_by_time.name = "by time";
  vib_by_time.max_time_s = 0.123456789;
  vib_by_time.cycles = vib_by_time.max_time_s * 30.0;
  StageSpec series;
  series.kind = StageSpec::Kind::vibrate;
  series.name = "measured";
  series.max_time_s = 0.004;
  series.motion.axes[0] = SampledMotion{{0.0, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3},
                                        {0.0, 1e-5, 2e-5, 1e-5, 0.0, -1e-5, -2e-5, -1e-5, 0.0, 1e-6}};
  StageSpec rest;
  rest.kind = StageSpec::Kind::rest;
  rest.name = "rest";
  rest.max_time_s = 0.05;
  s.stages = {settle, vib, vib_by_time, series, rest};
  expect_round_trip(s, cData);
  const std::string text = write_scene(s, cData);
  EXPECT_NE(text.find("cycles = 7.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("max_time_s = 0.004\n"), std::string::npos) << "no periodic axis: max_time_s";
}

TEST(SceneWriter, EveryInsertionMethodRoundTrips) {
  SceneSpec s = base_spec();
  MaterialProps g = s.materials[0];
  g.name = "glass";
  s.materials.push_back(g);
  s.insertion.seed = 987654321;
  s.insertion.clearance_m = 5e-6;
  s.insertion.region_radius_m = 2.8e-3;
  s.insertion.region_z_min_m = 1e-3;
  s.insertion.region_z_max_m = 9e-3;
  s.insertion.solid_fraction = 0.2;
  s.insertion.max_attempts = 5000;
  expect_round_trip(s, cData);

  SceneSpec e = base_spec();
  e.materials = s.materials;
  e.particles = {};
  e.insertion.method = InsertionSpec::Method::explicit_list;
  e.insertion.particles = {{-1, 0, 3e-4, 0.0, {-2.5e-4, 0.0, 5e-3}, {0.5, 0.0, 0.0}, {}},
                           {7, 1, 2e-4, 2500.0, {2.5e-4, 1e-5, 5e-3}, {-0.5, 0.1, 0.0}, {1.0, 2.0, 3.0}}};
  expect_round_trip(e, cData);

  SceneSpec d = e;
  d.insertion = {};
  d.insertion.method = InsertionSpec::Method::data_file;
  d.insertion.path = cDataFile;
  d.insertion.type_materials = {1, 0, 1};
  expect_round_trip(d, cData);
  EXPECT_NE(write_scene(d, cData).find("path = \"gauss_n1500_dc4p5mm.data\"\n"), std::string::npos);
  d.insertion.type_materials.clear();
  d.insertion.zero_velocities = true;
  expect_round_trip(d, cData);

  SceneSpec c = d;
  c.insertion.method = InsertionSpec::Method::checkpoint;
  c.insertion.type_materials.clear();
  expect_round_trip(c, cData);
  c.insertion.zero_velocities = false;
  expect_round_trip(c, cData);
}

TEST(SceneWriter, PathsAreRelativeToTheBaseWhenTheyCanBe) {
  SceneSpec s = base_spec();
  s.particles = {};
  s.insertion.method = InsertionSpec::Method::checkpoint;
  s.insertion.path = cDataFile;
  const std::filesystem::path up = cData / "..";
  s.insertion.path = up / "data" / "gauss_n1500_dc4p5mm.data";
  EXPECT_NE(write_scene(s, up).find("path = \"data/gauss_n1500_dc4p5mm.data\"\n"), std::string::npos);
  expect_round_trip(s, up);
  // Up and down again, as the examples do: examples/scenes/../peers/...
  const SceneSpec s1 = load_scene(cExamples / "s1_settle.toml");
  const std::string s1_text = write_scene(s1, cExamples);
  EXPECT_NE(s1_text.find("path = \"../peers/S1_init_N10000.data\"\n"), std::string::npos) << s1_text;
  // A base the path does not lie under: written as held (absolute), and so it still resolves.
  const std::filesystem::path elsewhere = std::filesystem::temp_directory_path();
  s.insertion.path = std::filesystem::absolute(cDataFile);
  EXPECT_NE(write_scene(s, elsewhere).find("path = \"" + s.insertion.path.generic_string() + "\"\n"), std::string::npos)
      << write_scene(s, elsewhere);
  expect_round_trip(s, elsewhere);
}

TEST(SceneWriter, MeasureAndOutputOptionsRoundTrip) {
  SceneSpec s = base_spec();
  s.measure = {{}, 0.9e-3, 0.6e-3, false, 3e-4, false, 2e-4, 1e-6};
  s.output = {1e-3, 0.01, 0.02, false, false, false, VtkFormat::legacy, true};
  expect_round_trip(s, cData);
  s.output.vtk_format = VtkFormat::xml;
  expect_round_trip(s, cData);
  s.measure.slab_heights_m = {1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3, 10e-3, 11e-3};
  s.measure.peer_region = true;
  s.output.dump = true;
  expect_round_trip(s, cData);
}

TEST(SceneWriter, DoublesComeBackBitForBit) {
  std::vector<double> v{0.1, 1.0 / 3.0, 2.0 / 3.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                        -0.0, 30.0, 123456789012345680000.0, 9007199254740993.0, 1e23, 4.35e-6, -7.0e-300};
  std::mt19937_64 rng(20261217);
  while (v.size() < 2000) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) v.push_back(d);
  }
  SceneSpec s = base_spec();
  s.measure.slab_heights_m = v;
  const SceneSpec back = parse_scene(write_scene(s, cData), s.file.string(), cData);
  ASSERT_EQ(back.measure.slab_heights_m.size(), v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.measure.slab_heights_m[k]), std::bit_cast<std::uint64_t>(v[k]))
        << "element " << k << ": " << v[k];
  }
  const std::string text = write_scene(base_spec(), cData);
  EXPECT_NE(text.find("hertz_steps = 30.0\n"), std::string::npos) << "integral doubles are TOML floats";
  EXPECT_NE(text.find("threads = 1\n"), std::string::npos) << "integers stay integers";
  EXPECT_NE(text.find("youngs_modulus_pa = 5e+07\n"), std::string::npos) << text;
}

// The text of an invalid spec is written as given and refused by parse_scene, naming the field.
void expect_refused(const SceneSpec& inSpec, const std::string& inField) {
  const std::string text = write_scene(inSpec, cData);
  try {
    (void)parse_scene(text, "bad.toml", cData);
    ADD_FAILURE() << inField << ": parse_scene accepted\n" << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(inField), std::string::npos) << e.what();
  }
}

TEST(SceneWriter, InvalidSpecsAreWrittenAndRefusedByTheParserNamingTheField) {
  SceneSpec s = base_spec();
  s.container.diameter_m = -6e-3;
  expect_refused(s, "container.diameter_m");
  s = base_spec();
  s.materials[0].poisson_ratio = 0.6;
  expect_refused(s, "materials[0].poisson_ratio");
  s = base_spec();
  s.gravity_m_s2.z = std::numeric_limits<double>::quiet_NaN();
  expect_refused(s, "engine.gravity_m_s2");
  s = base_spec();
  s.threads = 0;
  expect_refused(s, "engine.threads");
  s = base_spec();
  s.container.moving_walls = {"roof"};
  expect_refused(s, "container.moving_walls");
  s = base_spec();
  s.stages[0].check_interval_s = std::numeric_limits<double>::infinity();
  expect_refused(s, "stages[0].check_interval_s");
  s = base_spec();
  s.particles = {};
  s.insertion.method = InsertionSpec::Method::explicit_list;
  s.insertion.particles = {{3, 0, -3e-4, 0.0, {}, {}, {}}};
  expect_refused(s, "insertion.particles[0].diameter_m");
  s.insertion.particles[0] = {0, 0, 3e-4, 0.0, {}, {}, {}};
  expect_refused(s, "insertion.particles[0].id");
}

TEST(SceneWriter, ThrowsOnlyForWhatTheTextCannotExpress) {
  auto field_of = [](const SceneSpec& inS) -> std::string {
    try {
      (void)write_scene(inS, cData);
    } catch (const InputError& e) {
      return e.where();
    }
    return "written";
  };
  SceneSpec s = base_spec();
  s.particles.material = 1;
  EXPECT_EQ(field_of(s), "particles.material");
  s = base_spec();
  s.insertion.seed = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(field_of(s), "insertion.seed");
  s = base_spec();
  s.particles.psd = model::SizeDistribution(model::GaussianSize{30e-6, 5e-6}, 21e-6, 37e-6);
  EXPECT_EQ(field_of(s), "particles.psd");
}

TEST(SceneWriter, EqualityNoticesEveryKindOfChange) {
  const SceneSpec a = base_spec();
  EXPECT_TRUE(a == base_spec());
  auto differs = [&](auto inChange) {
    SceneSpec b = base_spec();
    inChange(b);
    return !(a == b);
  };
  EXPECT_TRUE(differs([](SceneSpec& b) { b.file = "other.toml"; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.materials[0].rolling_damping = 0.31; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.mixing.surface_energy = MixingRule::min; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.contact.vdw_cutoff_m = 2e-6; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.time_step.hertz_steps = 31.0; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.stability.check_every_steps = 51; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.particles.psd = model::SizeDistribution::mono(301e-6); }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.particles.psd.reset(); }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.particles.psd = model::SizeDistribution(model::MonoSize{300e-6}, 2e-4, 4e-4); }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.insertion.path = "x"; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.container.moving_walls.pop_back(); }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.stages[0].motion.axes[1] = SineMotion{}; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.measure.slab_heights_m[2] = 24e-3; }));
  EXPECT_TRUE(differs([](SceneSpec& b) { b.output.final_state_csv = true; }));
  using model::SizeDistribution;
  EXPECT_FALSE(SizeDistribution::gaussian(30e-6, 5e-6, 3.0) == SizeDistribution::gaussian(30e-6, 5e-6, 2.9));
  EXPECT_FALSE(SizeDistribution::gaussian(30e-6, 5e-6) == SizeDistribution::lognormal(30e-6, 1.2));
  EXPECT_FALSE(SizeDistribution::measured({1e-4, 2e-4}, {0.0, 100.0}) == SizeDistribution::measured({1e-4, 3e-4}, {0.0, 100.0}));
}

}  // namespace
}  // namespace rigtwin::sim
