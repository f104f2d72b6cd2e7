// `rigtwin sim run|check` through the real binary (tests/app/run_cli.hpp): a small settle scene
// runs and prints the --json summary with units; its checkpoint restarts a second run; a bad
// scene exits 2 naming the file, line and key.
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

const std::filesystem::path cData = std::filesystem::path(RIGTWIN_SOURCE_DIR) / "tests" / "app" / "data";

TEST(CliSim, RunPrintsTheJsonSummaryWithUnits) {
  TempDir out;
  const CliResult r = run_cli({"-q", "sim", "run", (cData / "sim_small_settle.toml").string(), "--json", "--out",
                               out.path.string(), "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["particles"], 150);
  EXPECT_EQ(j["steps"], 5000);
  EXPECT_NEAR(j["simulated_time_s"].get<double>(), 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(j["dt_s"].get<double>(), 2e-6);
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_GT(j["particle_steps_per_s"].get<double>(), 0.0);
  EXPECT_EQ(j["particles_lost"], 0);
  EXPECT_LT(j["max_overlap_over_radius"].get<double>(), 0.1);
  EXPECT_TRUE(j["kinetic_energy_j"].is_number());
  // 300 um steel with gamma = 0 cannot stick: "auto" adhesion is skipped and says why.
  bool adhesion_skipped = false;
  for (const auto& t : j["physics_skipped"]) {
    if (t["term"] == "adhesion") adhesion_skipped = t["reason"].get<std::string>().find("Bond") != std::string::npos;
  }
  EXPECT_TRUE(adhesion_skipped) << j["physics_skipped"].dump();
  EXPECT_EQ(j["measurements"]["slabs"].size(), 1u);
  EXPECT_TRUE(j["measurements"]["slabs"][0]["packing_fraction"].is_number());
  EXPECT_TRUE(j["measurements"]["bulk_eq8"]["packing_density"].is_number());
  EXPECT_TRUE(j["measurements"]["coordination_number"].is_number());
  EXPECT_TRUE(std::filesystem::is_regular_file(out.path / "settled.ckpt"));
  EXPECT_TRUE(std::filesystem::is_regular_file(out.path / "series.csv"));
  EXPECT_TRUE(std::filesystem::is_regular_file(out.path / "dump.lammpstrj"));

  // A second scene continues from the checkpoint.
  const auto scene2 = out.path / "continue.toml";
  {
    std::ifstream in(cData / "sim_small_settle.toml");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("method = \"random\"\nseed = 5\nsolid_fraction = 0.2"), 47,
                 "method = \"checkpoint\"\npath = \"settled.ckpt\"");
    text.replace(text.find("checkpoint = \"settled.ckpt\""), 27, "");
    std::ofstream o(scene2);
    o << text;
  }
  // Without -q it shows its progress with the time left on stderr (issue 19), ending at 100 %;
  // stdout keeps the JSON alone.
  const CliResult r2 = run_cli({"sim", "run", scene2.string(), "--json", "--out", (out.path / "second").string()});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(r2.err.find("100 %, stage 1/1"), std::string::npos) << r2.err;
  EXPECT_NE(r2.err.find(" s left"), std::string::npos) << r2.err;
  const auto j2 = nlohmann::json::parse(r2.out);
  EXPECT_EQ(j2["steps"], 5000);
  // Its ParaView collection: the frames' files with the simulated time (docs/scenes.md "Output").
  EXPECT_TRUE(std::filesystem::is_regular_file(out.path / "second" / "particles.pvd"));
  EXPECT_TRUE(std::filesystem::is_regular_file(out.path / "second" / "particles_final.vtp"));
  EXPECT_NEAR(j2["stages"][0]["start_time_s"].get<double>(), 0.01, 1e-12);
}

// A ParaView collection that cannot be written (its name taken by a folder: root cannot write
// there either) is one line naming the file, exit 2 (issue 19).
TEST(CliSim, UnwritablePvdIsOneLineNamingThePath) {
  TempDir out;
  std::filesystem::create_directories(out.path / "particles.pvd");
  const CliResult r = run_cli({"-q", "sim", "run", (cData / "sim_small_settle.toml").string(), "--out",
                               out.path.string(), "--threads", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((out.path / "particles.pvd").string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(CliSim, CheckValidatesWithoutRunning) {
  const CliResult r = run_cli({"sim", "check", (cData / "sim_small_settle.toml").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["valid"], true);
  EXPECT_EQ(j["insertion"], "random");
}

TEST(CliSim, BadSceneExitsTwoNamingTheKey) {
  const auto path = (cData / "sim_bad_key.toml").string();
  for (const char* sub : {"check", "run"}) {
    const CliResult r = run_cli({"sim", sub, path});
    EXPECT_EQ(r.exit_code, 2) << sub;
    EXPECT_NE(r.err.find("sim_bad_key.toml:25: stages[1].motion.z.frequency_hz"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("expected a number > 0 (Hz)"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  const CliResult missing = run_cli({"sim", "run", "/nonexistent/scene.toml"});
  EXPECT_EQ(missing.exit_code, 2);
  const CliResult threads = run_cli({"sim", "run", (cData / "sim_small_settle.toml").string(), "--threads", "0"});
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_NE(threads.err.find("--threads"), std::string::npos);
}

}  // namespace
}  // namespace rigtwin::test
