// Scene files (sim/scene.hpp, docs/scenes.md): the examples parse; errors name file, line and
// key path; unknown keys are errors; relative paths resolve against the scene's folder.
#include "rigtwin/sim/scene.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <string>

#include "rigtwin/model/error.hpp"
#include "test_data.hpp"

namespace rigtwin::sim {
namespace {

using test::cData;
using test::cExamples;

const std::string cBase = R"(
[[materials]]
name = "m"
youngs_modulus_pa = 5e7
density_kg_m3 = 7980
[container]
diameter_m = 6e-3
height_m = 20e-3
[particles]
count = 100
[particles.psd]
kind = "mono"
diameter_m = 300e-6
[insertion]
method = "random"
seed = 7
[[stages]]
kind = "settle"
max_time_s = 0.01
)";

std::string error_of(const std::string& text) {
  try {
    (void)parse_scene(text, "t.toml", cData);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scene, ExamplesParse) {
  const SceneSpec s1 = load_scene(cExamples / "s1_settle.toml");
  EXPECT_EQ(s1.name, "S1 settle");
  EXPECT_EQ(s1.insertion.method, InsertionSpec::Method::data_file);
  EXPECT_TRUE(std::filesystem::is_regular_file(s1.insertion.path));
  EXPECT_DOUBLE_EQ(s1.time_step.fixed_s, 2e-6);
  EXPECT_DOUBLE_EQ(s1.materials[0].youngs_modulus_pa, 5e7);
  EXPECT_EQ(s1.contact.rolling, RollingModel::cdt);
  const SceneSpec s2 = load_scene(cExamples / "s2_vibrate.toml");
  ASSERT_EQ(s2.stages.size(), 3u);
  EXPECT_EQ(s2.stages[1].kind, StageSpec::Kind::vibrate);
  EXPECT_NEAR(s2.stages[1].max_time_s, 0.5, 1e-15);  // 15 cycles at 30 Hz
  const auto* z = std::get_if<OneMinusCosMotion>(&s2.stages[1].motion.axes[2]);
  ASSERT_NE(z, nullptr);
  EXPECT_DOUBLE_EQ(z->amplitude_m, 1e-4);
  EXPECT_EQ(s2.container.moving_walls, std::vector<std::string>{"floor"});
  const SceneSpec h = load_scene(cExamples / "hertz_collision.toml");
  ASSERT_EQ(h.insertion.particles.size(), 2u);
  EXPECT_DOUBLE_EQ(h.insertion.particles[1].velocity_m_s.x, -0.5);
  EXPECT_DOUBLE_EQ(h.gravity_m_s2.z, 0.0);
  const SceneSpec f = load_scene(cExamples / "fine_gaussian_jkr_vdw.toml");
  EXPECT_EQ(f.contact.adhesion, AdhesionModel::jkr_vdw);
  ASSERT_TRUE(f.particles.psd.has_value());
  EXPECT_EQ(f.particles.psd->name(), "gaussian");
  EXPECT_DOUBLE_EQ(f.materials[0].density_kg_m3, 7980.0);  // from the catalogue
  EXPECT_DOUBLE_EQ(f.time_step.fixed_s, 0.0);               // automatic
}

TEST(Scene, UnknownKeysAreErrorsNamingThePathAndLine) {
  const std::string e = error_of(cBase + "[[stages]]\nkind = \"rest\"\nmax_time_s = 0.1\nmax_tme_s = 0.2\n");
  EXPECT_NE(e.find("t.toml:23: stages[1].max_tme_s"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(error_of(cBase + "[contcat]\nnormal = \"x\"\n").find("t.toml:20: contcat: unknown key"), std::string::npos);
  EXPECT_NE(error_of(cBase + "[contact]\nnromal = \"x\"\n").find("contact.nromal: unknown key"), std::string::npos);
}

TEST(Scene, BadValuesNameTheKeyAndWhatWasExpected) {
  const std::string vib = "[[stages]]\nkind = \"vibrate\"\ncycles = 3\n[stages.motion.z]\namplitude_m = 1e-4\nfrequency_hz = -30\n";
  const std::string e = error_of(cBase + vib);
  EXPECT_NE(e.find("stages[1].motion.z.frequency_hz"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number > 0 (Hz), got -30"), std::string::npos) << e;
  EXPECT_NE(error_of(cBase + "[contact]\nnormal = \"hooke\"\n").find("contact.normal"), std::string::npos);
  EXPECT_NE(error_of(cBase + "[time_step]\nfixed_s = \"fast\"\n").find("time_step.fixed_s: expected a number (s), got a string"),
            std::string::npos);
  EXPECT_NE(error_of(cBase + "[time_step]\nfixed_s = 1e-6\nrayleigh_fraction = 0.2\n").find("not both"), std::string::npos);
  EXPECT_NE(error_of(cBase + "[[stages]]\nkind = \"shake\"\n").find("stages[1].kind: unknown stage kind 'shake'"),
            std::string::npos);
  EXPECT_NE(error_of(cBase + "[[stages]]\nkind = \"vibrate\"\nmax_time_s = 1\n").find("stages[1]: a vibrate stage needs"),
            std::string::npos);
  // A PSD rejected by model/psd names the psd table.
  std::string bad = cBase;
  bad.replace(bad.find("kind = \"mono\"\ndiameter_m = 300e-6"), 33,
              "kind = \"lognormal\"\ngeometric_mean_m = 3e-4\ngeometric_std = 0.5");
  EXPECT_NE(error_of(bad).find("particles.psd"), std::string::npos) << error_of(bad);
}

TEST(Scene, TomlSyntaxErrorNamesTheLine) {
  const std::string e = error_of("[[materials]]\nname = \"m\"\nyoungs_modulus_pa = = 5\n");
  EXPECT_EQ(e.rfind("t.toml:3", 0), 0u) << e;
}

TEST(Scene, RequiredPartsAndInsertionChecks) {
  EXPECT_NE(error_of("[container]\ndiameter_m = 1\nheight_m = 1\n").find("[[materials]]"), std::string::npos);
  std::string no_stage = cBase.substr(0, cBase.find("[[stages]]"));
  EXPECT_NE(error_of(no_stage).find("[[stages]]"), std::string::npos);
  std::string missing = cBase;
  missing.replace(missing.find("method = \"random\"\nseed = 7"), 26, "method = \"data_file\"\npath = \"nope.data\"");
  EXPECT_NE(error_of(missing).find("insertion.path: no such file"), std::string::npos) << error_of(missing);
  std::string wrong_key = cBase;
  wrong_key.replace(wrong_key.find("seed = 7"), 8, "path = \"x.data\"");
  EXPECT_NE(error_of(wrong_key).find("unknown key for insertion method 'random'"), std::string::npos) << error_of(wrong_key);
}

TEST(Scene, DataFilePathIsRelativeToTheScene) {
  std::string s = cBase;
  s.replace(s.find("method = \"random\"\nseed = 7"), 26, "method = \"data_file\"\npath = \"gauss_n1500_dc4p5mm.data\"");
  const SceneSpec spec = parse_scene(s, "t.toml", cData);
  EXPECT_EQ(spec.insertion.path, cData / "gauss_n1500_dc4p5mm.data");
}

TEST(Scene, MotionSeriesFromInlineArraysAndSineDefaults) {
  const std::string vib =
      "[[stages]]\nkind = \"vibrate\"\nmax_time_s = 0.1\n[stages.motion.x]\nlaw = \"series\"\n"
      "times_s = [0, 0.05, 0.1]\ndisplacement_m = [0, 1e-4, 0]\n[stages.motion.z]\namplitude_m = 1e-4\n"
      "frequency_hz = 30\nphase_deg = 90\nramp_s = 0.01\n";
  const SceneSpec s = parse_scene(cBase + vib, "t.toml", cData);
  const auto& st = s.stages[1];
  ASSERT_TRUE(std::holds_alternative<SampledMotion>(st.motion.axes[0]));
  const auto& z = std::get<SineMotion>(st.motion.axes[2]);
  EXPECT_NEAR(z.phase_rad, std::numbers::pi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(z.ramp_s, 0.01);
  EXPECT_NEAR(st.cycles, 3.0, 1e-12);
  EXPECT_NE(error_of(cBase + "[[stages]]\nkind = \"vibrate\"\nmax_time_s = 0.1\n[stages.motion.x]\nlaw = \"series\"\n"
                              "times_s = [0, 0.1, 0.05]\ndisplacement_m = [0, 1, 0]\n")
                .find("increase strictly"),
            std::string::npos);
}

}  // namespace
}  // namespace rigtwin::sim
