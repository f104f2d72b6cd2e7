// `rigtwin experiment|powder|container` end to end: the real binary on a real temporary file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/model/density.hpp"
#include "run_cli.hpp"

using rigtwin::test::CliResult;
using rigtwin::test::run_cli;
using rigtwin::test::TempDir;

namespace {

const std::string cBefore = "52.1,51.8,52.4,52.0,51.9,52.3,52.2,51.7,52.0,52.1";
const std::string cAfter = "46.0,46.2,45.9,46.1,46.3,45.8,46.0,46.1,46.2,45.9";

std::string show(const CliResult& r) { return "exit " + std::to_string(r.exit_code) + "\nout: " + r.out + "\nerr: " + r.err; }

struct CliDb {
  TempDir dir;
  std::string db = (dir.path / "lab.db").string();
  CliDb() {
    const auto p = run_cli({"powder", "add", "--db", db, "--name", "316L-30", "--material", "316L", "--psd", "gaussian",
                            "--mean-um", "30", "--std-um", "6"});
    EXPECT_EQ(p.exit_code, 0) << show(p);
    const auto c = run_cli({"container", "add", "--db", db, "--name", "cyl50", "--diameter-mm", "50", "--height-mm",
                            "100", "--diameter-tolerance-mm", "0.05"});
    EXPECT_EQ(c.exit_code, 0) << show(c);
  }
  std::vector<std::string> add_args() const {
    return {"experiment", "add", "--db", db, "--powder", "316L-30", "--container", "cyl50", "--mass-g", "500",
            "--heights-before-mm", cBefore, "--heights-after-mm", cAfter, "--inverter-hz-x", "30",
            "--inverter-hz-y", "30", "--eccentric-x", "2", "--table", "middle", "--duration-s", "600",
            "--operator", "A. Tester", "--note", "first run, \"quoted\""};
  }
  std::int64_t experiments() const {
    rigtwin::db::Connection c(db, rigtwin::db::OpenMode::read_only);
    auto st = c.prepare("SELECT (SELECT count(*) FROM experiments) + (SELECT count(*) FROM height_readings)");
    st.step();
    return st.column_int64(0);
  }
};

}  // namespace

TEST(CliExperiment, AddShowListExportRoundTrip) {
  CliDb t;
  auto args = t.add_args();
  args.push_back("--json");
  const auto add = run_cli(args);
  ASSERT_EQ(add.exit_code, 0) << show(add);
  const auto j = nlohmann::json::parse(add.out);
  EXPECT_EQ(j["experiment_id"], 1);
  EXPECT_EQ(j["rig"], "yang2020");
  EXPECT_EQ(j["carrying_table"], "middle");
  EXPECT_DOUBLE_EQ(j["powder_mass_g"].get<double>(), 500.0);
  ASSERT_EQ(j["phases"].size(), 2u);

  // Eq. 8 as the model computes it from the same inputs (seed paper; model/density.hpp).
  rigtwin::model::DensityInput d;
  d.powder_mass_kg = 0.5;
  d.particle_density_kg_m3 = 7980.0;  // 316L from the catalogue
  d.container_diameter_m = 0.05;
  d.diameter_tolerance_m = 0.05e-3;
  d.balance_resolution_kg = 1e-5;
  for (double h : {46.0, 46.2, 45.9, 46.1, 46.3, 45.8, 46.0, 46.1, 46.2, 45.9}) d.heights_m.push_back(h * 1e-3);
  const auto ref = rigtwin::model::packing_density(d);
  EXPECT_NEAR(j["phases"][1]["packing_density"].get<double>(), ref.packing_density, 1e-12);
  EXPECT_NEAR(j["phases"][1]["standard_uncertainty"].get<double>(), ref.standard_uncertainty, 1e-12);
  EXPECT_EQ(j["phases"][1]["heights_mm"].size(), 10u);

  const auto text = run_cli({"experiment", "show", "1", "--db", t.db});
  ASSERT_EQ(text.exit_code, 0) << show(text);
  EXPECT_NE(text.out.find("packing_density"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("+-"), std::string::npos) << text.out;

  ASSERT_EQ(run_cli(t.add_args()).exit_code, 0);
  const auto list = run_cli({"experiment", "list", "--db", t.db, "--json"});
  ASSERT_EQ(list.exit_code, 0) << show(list);
  EXPECT_EQ(nlohmann::json::parse(list.out).size(), 2u);
  const auto list_text = run_cli({"experiment", "list", "--db", t.db});
  EXPECT_NE(list_text.out.find("316L-30"), std::string::npos) << list_text.out;

  const auto csv = run_cli({"experiment", "export", "--db", t.db});
  ASSERT_EQ(csv.exit_code, 0) << show(csv);
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 5);  // header + 2 x 2 phases
  const auto out_file = (t.dir.path / "out.csv").string();
  const auto to_file = run_cli({"experiment", "export", "--db", t.db, "--id", "2", "--out", out_file});
  ASSERT_EQ(to_file.exit_code, 0) << show(to_file);
  std::ifstream f(out_file);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string file_csv = ss.str();
  EXPECT_EQ(std::count(file_csv.begin(), file_csv.end(), '\n'), 3);
  EXPECT_NE(file_csv.find("\"first run, \"\"quoted\"\"\""), std::string::npos) << file_csv;
}

TEST(CliExperiment, PowderAndContainerListsAreJsonWithUnits) {
  CliDb t;
  const auto p = run_cli({"powder", "list", "--db", t.db, "--json"});
  ASSERT_EQ(p.exit_code, 0) << show(p);
  const auto pj = nlohmann::json::parse(p.out);
  ASSERT_EQ(pj.size(), 1u);
  EXPECT_EQ(pj[0]["particle_density_kg_m3"], 7980.0);
  EXPECT_DOUBLE_EQ(pj[0]["mean_um"].get<double>(), 30.0);
  const auto c = run_cli({"container", "list", "--db", t.db, "--json"});
  ASSERT_EQ(c.exit_code, 0) << show(c);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(c.out)[0]["inner_diameter_mm"].get<double>(), 50.0);
  const auto dup = run_cli({"container", "add", "--db", t.db, "--name", "cyl50", "--diameter-mm", "40", "--height-mm", "80"});
  EXPECT_EQ(dup.exit_code, 2) << show(dup);
  EXPECT_NE(dup.err.find("--name"), std::string::npos) << dup.err;
}

TEST(CliExperiment, DefaultDbIsRigtwinDbInTheCurrentFolder) {
  TempDir dir;
  const auto c = run_cli({"container", "add", "--name", "c", "--diameter-mm", "50", "--height-mm", "100"}, dir.path);
  ASSERT_EQ(c.exit_code, 0) << show(c);
  EXPECT_TRUE(std::filesystem::exists(dir.path / "rigtwin.db"));
}

// RIGTWIN_DB (app/src/db_cli.hpp) replaces rigtwin.db as the default of every --db; a --db given
// still wins.
TEST(CliExperiment, RigtwinDbEnvironmentIsTheDefaultDatabase) {
  TempDir dir;
  const std::filesystem::path lab = dir.path / "lab.db";
  auto in_child = [&] {
    if (::chdir(dir.path.c_str()) != 0) ::_exit(126);
    ::setenv("RIGTWIN_DB", lab.c_str(), 1);
  };
  const std::vector<std::string> add = {"container", "add", "--name", "c", "--diameter-mm", "50", "--height-mm", "100"};
  ASSERT_EQ(rigtwin::test::wait_exit(rigtwin::test::spawn_rigtwin(add, in_child)), 0);
  EXPECT_TRUE(std::filesystem::exists(lab));
  EXPECT_FALSE(std::filesystem::exists(dir.path / "rigtwin.db"));
  const std::filesystem::path other = dir.path / "other.db";
  ASSERT_EQ(rigtwin::test::wait_exit(rigtwin::test::spawn_rigtwin(rigtwin::test::with(add, {"--db", other.string()}), in_child)), 0);
  EXPECT_TRUE(std::filesystem::exists(other));
  // --help names the variable.
  const auto help = run_cli({"experiment", "list", "--help"});
  EXPECT_NE(help.out.find("RIGTWIN_DB"), std::string::npos) << help.out;
}

// --version: the version and the commit, exit 0, no database needed or created.
TEST(CliExperiment, VersionNamesTheCommitWithoutADatabase) {
  TempDir dir;
  const auto r = run_cli({"--version"}, dir.path);
  EXPECT_EQ(r.exit_code, 0) << show(r);
  EXPECT_EQ(r.out.rfind("rigtwin 0.", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("+g"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path));
}

struct CliBad {
  const char* name;
  const char* flag;   // must appear in the one-line error
  const char* key;    // option to replace (or add)
  const char* value;
};

class CliExperimentBadInput : public ::testing::TestWithParam<CliBad> {};

TEST_P(CliExperimentBadInput, ExitsTwoNamingTheFlagAndWritesNothing) {
  CliDb t;
  ASSERT_EQ(run_cli(t.add_args()).exit_code, 0);
  const auto before = t.experiments();
  auto args = t.add_args();
  const auto it = std::find(args.begin(), args.end(), std::string(GetParam().key));
  if (it != args.end()) *(it + 1) = GetParam().value;
  else {
    args.push_back(GetParam().key);
    args.push_back(GetParam().value);
  }
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << show(r);
  EXPECT_NE(r.err.find(GetParam().flag), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(t.experiments(), before);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliExperimentBadInput,
    ::testing::Values(CliBad{"NegativeMass", "--mass-g", "--mass-g", "-5"},
                      CliBad{"TextMass", "--mass-g", "--mass-g", "five hundred"},
                      CliBad{"ZeroHeight", "--heights-before-mm[2]", "--heights-before-mm",
                             "52,52,0,52,52,52,52,52,52,52"},
                      CliBad{"NegativeAfterHeight", "--heights-after-mm[9]", "--heights-after-mm",
                             "46,46,46,46,46,46,46,46,46,-46"},
                      CliBad{"TextHeight", "--heights-before-mm[1]", "--heights-before-mm",
                             "52,abc,52,52,52,52,52,52,52,52"},
                      CliBad{"TooFewHeights", "--heights-before-mm", "--heights-before-mm", "52,52,52,52,52,52,52,52,52"},
                      CliBad{"HeightAboveContainer", "--heights-after-mm[0]", "--heights-after-mm",
                             "146,46,46,46,46,46,46,46,46,46"},
                      CliBad{"TextInverter", "--inverter-hz-y", "--inverter-hz-y", "fast"},
                      CliBad{"NegativeInverter", "--inverter-hz-x", "--inverter-hz-x", "-30"},
                      CliBad{"BadTable", "--table", "--table", "roof"},
                      CliBad{"TextDuration", "--duration-s", "--duration-s", "10min"},
                      CliBad{"UnknownPowder", "--powder", "--powder", "flour"},
                      CliBad{"UnknownContainer", "--container", "--container", "jar"},
                      CliBad{"UnknownRig", "--rig", "--rig", "other-rig"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(CliExperiment, UnknownIdExitsTwo) {
  CliDb t;
  const auto r = run_cli({"experiment", "show", "42", "--db", t.db});
  EXPECT_EQ(r.exit_code, 2) << show(r);
  EXPECT_NE(r.err.find("experiment 42 not found"), std::string::npos) << r.err;
  const auto bad = run_cli({"experiment", "show", "forty-two", "--db", t.db});
  EXPECT_EQ(bad.exit_code, 2) << show(bad);
  EXPECT_NE(bad.err.find("ID"), std::string::npos) << bad.err;
  const auto exp = run_cli({"experiment", "export", "--db", t.db, "--id", "7"});
  EXPECT_EQ(exp.exit_code, 2) << show(exp);
  EXPECT_NE(exp.err.find("--id"), std::string::npos) << exp.err;
}

TEST(CliExperiment, MissingDatabaseFileExitsTwoAndIsNotCreated) {
  TempDir dir;
  const auto file = (dir.path / "none.db").string();
  for (const auto& sub : {"list", "export"}) {
    const auto r = run_cli({"experiment", sub, "--db", file});
    EXPECT_EQ(r.exit_code, 2) << show(r);
    EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(CliExperiment, ReadOnlyDatabaseRefusesAddButLists) {
  CliDb t;
  ASSERT_EQ(run_cli(t.add_args()).exit_code, 0);
  ASSERT_EQ(::chmod(t.db.c_str(), 0444), 0);
  const auto r = run_cli(t.add_args());
  EXPECT_EQ(r.exit_code, 2) << show(r);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  const auto list = run_cli({"experiment", "list", "--db", t.db, "--json"});
  EXPECT_EQ(list.exit_code, 0) << show(list);
  ::chmod(t.db.c_str(), 0644);
  EXPECT_EQ(t.experiments(), 21);  // one experiment + its 10 "before" and 10 "after" heights
}

TEST(CliExperiment, NewerSchemaIsRefusedWithBothVersions) {
  CliDb t;
  {
    rigtwin::db::Connection c(t.db);
    c.exec("PRAGMA user_version = 42");
  }
  const auto r = run_cli({"experiment", "list", "--db", t.db});
  EXPECT_EQ(r.exit_code, 2) << show(r);
  EXPECT_NE(r.err.find("42"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::to_string(rigtwin::db::latest_schema_version())), std::string::npos) << r.err;
  const auto add = run_cli(t.add_args());
  EXPECT_EQ(add.exit_code, 2) << show(add);
}

TEST(CliExperiment, NotADatabaseExitsTwo) {
  TempDir dir;
  const auto file = (dir.path / "notes.db").string();
  std::ofstream(file) << "plain text, certainly not an SQLite database header at all..................";
  const auto r = run_cli({"experiment", "list", "--db", file});
  EXPECT_EQ(r.exit_code, 2) << show(r);
  EXPECT_NE(r.err.find("not an SQLite database"), std::string::npos) << r.err;
}
