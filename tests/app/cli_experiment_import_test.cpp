// `rigtwin experiment import|edit|delete|history` end to end (issue 18): the real binary on a
// real file — a template filled in and imported once (again: nothing added), a bad sheet with
// every problem reported by line and column and nothing stored, edits and deletions audited.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "run_cli.hpp"

using rigtwin::test::CliResult;
using rigtwin::test::run_cli;
using rigtwin::test::TempDir;

namespace {

std::string shown(const CliResult& r) { return "exit " + std::to_string(r.exit_code) + "\nout: " + r.out + "\nerr: " + r.err; }

struct ImportLab {
  TempDir dir;
  std::string db = (dir.path / "lab.db").string();
  ImportLab() {
    EXPECT_EQ(run_cli({"powder", "add", "--db", db, "--name", "316L-30", "--material", "316L", "--psd", "gaussian",
                       "--mean-um", "30", "--std-um", "6"}).exit_code, 0);
    EXPECT_EQ(run_cli({"container", "add", "--db", db, "--name", "cyl50", "--diameter-mm", "50", "--height-mm", "100"})
                  .exit_code, 0);
  }
  std::int64_t count(const char* table) const {
    rigtwin::db::Connection c(db, rigtwin::db::OpenMode::read_only);
    auto st = c.prepare(std::string("SELECT count(*) FROM ") + table);
    st.step();
    return st.column_int64(0);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = (dir.path / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

/// The template's header line, and a row for it: mass, before and after heights, a note.
std::string template_header(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.starts_with("#")) last = line;
  return last;
}

std::string filled_row(const std::string& header, const std::string& mass, const std::string& before,
                       const std::string& after, const std::string& note) {
  std::istringstream cols(header);
  std::string c, row;
  bool first = true;
  while (std::getline(cols, c, ',')) {
    std::string v;
    if (c == "powder") v = "316L-30";
    else if (c == "container") v = "cyl50";
    else if (c == "mass_g") v = mass;
    else if (c.starts_with("height_before_")) v = before;
    else if (c.starts_with("height_after_")) v = after;
    else if (c == "inverter_hz_x") v = "30";
    else if (c == "duration_s") v = "600";
    else if (c == "operator") v = "A. Tester";
    else if (c == "note") v = note;
    else if (c == "time") v = "2026-12-01T10:15:00+01:00";
    row += (first ? "" : ",") + v;
    first = false;
  }
  return row + "\n";
}

}  // namespace

TEST(CliExperimentImport, TheTemplateFilledInImportsOnceAndAgainAddsNothing) {
  ImportLab lab;
  const auto t = run_cli({"experiment", "import", "--template"});
  ASSERT_EQ(t.exit_code, 0) << shown(t);
  const std::string header = template_header(t.out);
  ASSERT_NE(header.find("height_after_10_mm"), std::string::npos) << t.out;
  const std::string sheet = lab.write("sheet.csv", t.out + filled_row(header, "500", "52.0", "46.0", "first") +
                                                       filled_row(header, "499.5", "51.5", "45.5", "\"second, quoted\""));
  const auto dry = run_cli({"experiment", "import", "--db", lab.db, sheet, "--dry-run", "--json"});
  ASSERT_EQ(dry.exit_code, 0) << shown(dry);
  const auto dj = nlohmann::json::parse(dry.out);
  EXPECT_EQ(dj["added"], 2);
  EXPECT_EQ(dj["rows"][0]["status"], "would_add");
  EXPECT_EQ(lab.count("experiments"), 0);

  const auto imp = run_cli({"experiment", "import", "--db", lab.db, sheet, "--json"});
  ASSERT_EQ(imp.exit_code, 0) << shown(imp);
  const auto j = nlohmann::json::parse(imp.out);
  EXPECT_EQ(j["added"], 2);
  EXPECT_EQ(j["rows"][1]["line"], t.out.size() > 0 ? std::count(t.out.begin(), t.out.end(), '\n') + 2 : 0);
  const auto id = j["rows"][1]["experiment_id"].get<std::int64_t>();
  const auto show = run_cli({"experiment", "show", std::to_string(id), "--db", lab.db, "--json"});
  ASSERT_EQ(show.exit_code, 0) << shown(show);
  const auto e = nlohmann::json::parse(show.out);
  EXPECT_DOUBLE_EQ(e["powder_mass_g"].get<double>(), 499.5);
  EXPECT_EQ(e["note"], "second, quoted");
  EXPECT_EQ(e["created_at"], "2026-12-01T09:15:00.000Z");
  EXPECT_DOUBLE_EQ(e["phases"][1]["heights_mm"][0].get<double>(), 45.5);

  const auto again = run_cli({"experiment", "import", "--db", lab.db, sheet});
  ASSERT_EQ(again.exit_code, 0) << shown(again);
  EXPECT_NE(again.out.find("0 added, 2 already imported"), std::string::npos) << again.out;
  EXPECT_EQ(lab.count("experiments"), 2);
}

TEST(CliExperimentImport, ABadSheetReportsEveryRowAndColumnAndStoresNothing) {
  ImportLab lab;
  const std::string header = template_header(run_cli({"experiment", "import", "--template"}).out);
  std::string unknown = filled_row(header, "500", "52", "46", "b");
  unknown.replace(0, 7, "bronze9");
  const std::string sheet =
      lab.write("bad.csv", header + "\n" + filled_row(header, "500", "52", "46", "ok") +
                               filled_row(header, "5OO", "52", "46", "typo") + unknown +
                               filled_row(header, "500", "52", "46", "ok"));  // line 5 repeats line 2
  const auto r = run_cli({"experiment", "import", "--db", lab.db, sheet});
  EXPECT_EQ(r.exit_code, 2) << shown(r);
  EXPECT_NE(r.err.find("bad.csv:3: mass_g (E): expected a number, got '5OO'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.csv:4: powder (A): no powder 'bronze9'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.csv:5: the same experiment as row 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 problems in 3 rows; nothing imported"), std::string::npos) << r.err;
  EXPECT_EQ(lab.count("experiments"), 0);
  EXPECT_EQ(lab.count("experiment_imports"), 0);

  const std::string no_mass = lab.write("no_mass.csv", "powder,container,height_before_1_mm\n316L-30,cyl50,52\n");
  const auto m = run_cli({"experiment", "import", "--db", lab.db, no_mass});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("no_mass.csv:1: missing column 'mass_g'"), std::string::npos) << m.err;
  const auto missing = run_cli({"experiment", "import", "--db", lab.db, (lab.dir.path / "nope.csv").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("FILE: cannot read"), std::string::npos) << missing.err;
  // The template never overwrites a file unless told to.
  const auto over = run_cli({"experiment", "import", "--template", "--out", sheet});
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_NE(over.err.find("--out: '" + sheet + "' exists (pass --force"), std::string::npos) << over.err;
  EXPECT_EQ(run_cli({"experiment", "import", "--template", "--out", sheet, "--force"}).exit_code, 0);
}

TEST(CliExperimentImport, EditAndDeleteAreAuditedAndADeleteThatATwinUsesNeedsCascade) {
  ImportLab lab;
  const std::string header = template_header(run_cli({"experiment", "import", "--template"}).out);
  const auto imp = run_cli({"experiment", "import", "--db", lab.db,
                            lab.write("s.csv", header + "\n" + filled_row(header, "500", "52", "46", "n")), "--json"});
  ASSERT_EQ(imp.exit_code, 0) << shown(imp);
  const std::string id = std::to_string(nlohmann::json::parse(imp.out)["rows"][0]["experiment_id"].get<int>());

  const auto no_reason = run_cli({"experiment", "edit", id, "--db", lab.db, "--mass-g", "501"});
  EXPECT_EQ(no_reason.exit_code, 2);
  EXPECT_NE(no_reason.err.find("--reason: required"), std::string::npos) << no_reason.err;
  const auto too_tall = run_cli({"experiment", "edit", id, "--db", lab.db, "--heights-after-mm",
                                 "46,46,46,146,46,46,46,46,46,46", "--reason", "r"});
  EXPECT_EQ(too_tall.exit_code, 2);
  EXPECT_NE(too_tall.err.find("--heights-after-mm[3]"), std::string::npos) << too_tall.err;

  const auto edit = run_cli({"experiment", "edit", id, "--db", lab.db, "--mass-g", "501.25", "--operator", "B. Keeper",
                             "--reason", "balance re-read", "--json"});
  ASSERT_EQ(edit.exit_code, 0) << shown(edit);
  const auto ej = nlohmann::json::parse(edit.out);
  ASSERT_EQ(ej["changes"].size(), 2u);
  EXPECT_EQ(ej["changes"][0]["field"], "powder_mass_kg");
  EXPECT_EQ(ej["changes"][0]["old_value"], "0.5");
  EXPECT_EQ(ej["changes"][0]["new_value"], "0.50125");
  EXPECT_EQ(ej["changes"][1]["old_value"], "A. Tester");

  // A twin prediction of it makes a plain delete refuse.
  {
    auto c = rigtwin::db::open_database(lab.db);
    rigtwin::db::PredictionRecord p;
    p.experiment_id = std::stoll(id);
    p.content_hash = rigtwin::db::content_hash({"cli-audit"});
    p.code_version = "gtest";
    p.extrapolated_to_s = 600;
    p.value = 0.6;
    p.u = 0.01;
    p.law = "stretched_exponential";
    p.replicas = 1;
    p.replica_rows = {{0, std::nullopt, 0.6, 0.01, "stretched_exponential", true, "{}"}};
    (void)rigtwin::db::insert_prediction(c, p);
  }
  const auto refused = run_cli({"experiment", "delete", id, "--db", lab.db, "--reason", "wrong lot"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--cascade: experiment " + id + " is used by twin predictions"), std::string::npos)
      << refused.err;
  EXPECT_EQ(lab.count("experiments"), 1);
  const auto del = run_cli({"experiment", "delete", id, "--db", lab.db, "--reason", "wrong lot", "--cascade"});
  ASSERT_EQ(del.exit_code, 0) << shown(del);
  EXPECT_EQ(lab.count("experiments"), 0);
  EXPECT_EQ(lab.count("twin_predictions"), 0);

  const auto hist = run_cli({"experiment", "history", id, "--db", lab.db, "--json"});
  ASSERT_EQ(hist.exit_code, 0) << shown(hist);
  const auto h = nlohmann::json::parse(hist.out);
  ASSERT_GE(h.size(), 19u);
  EXPECT_EQ(h[0]["action"], "edit");
  EXPECT_EQ(h[0]["reason"], "balance re-read");
  bool mass_kept = false;
  for (const auto& e : h)
    mass_kept |= e["action"] == "delete" && e["field"] == "powder_mass_kg" && e["old_value"] == "0.50125";
  EXPECT_TRUE(mass_kept) << hist.out;
  // Re-importing the sheet does not bring the deleted experiment back.
  const auto re = run_cli({"experiment", "import", "--db", lab.db, (lab.dir.path / "s.csv").string()});
  ASSERT_EQ(re.exit_code, 0) << shown(re);
  EXPECT_EQ(lab.count("experiments"), 0);
}

TEST(CliExperimentImport, TheTemplateOfARigHasItsProtocolsHeightsAndItsSheetImports) {
  ImportLab lab;
  const auto rig = run_cli({"rig", "add", "--db", lab.db, "--name", "six", "--heights-per-phase", "6"});
  ASSERT_EQ(rig.exit_code, 0) << shown(rig);
  const auto t = run_cli({"experiment", "import", "--template", "--db", lab.db, "--rig", "six"});
  ASSERT_EQ(t.exit_code, 0) << shown(t);
  const std::string header = template_header(t.out);
  EXPECT_NE(header.find("height_after_6_mm"), std::string::npos) << header;
  EXPECT_EQ(header.find("height_before_7_mm"), std::string::npos) << header;
  std::string row = filled_row(header, "500", "52", "46", "six readings");
  row.replace(row.find("cyl50,") + 6, 0, "six");  // the rig column follows the container's
  const auto imp = run_cli({"experiment", "import", "--db", lab.db, lab.write("six.csv", header + "\n" + row), "--json"});
  ASSERT_EQ(imp.exit_code, 0) << shown(imp);
  const auto id = nlohmann::json::parse(imp.out)["rows"][0]["experiment_id"].get<int>();
  const auto e = nlohmann::json::parse(run_cli({"experiment", "show", std::to_string(id), "--db", lab.db, "--json"}).out);
  EXPECT_EQ(e["rig"], "six");
  EXPECT_EQ(e["phases"][0]["heights_mm"].size(), 6u);
  // Its flags belong to --template only; an unknown rig is named.
  const auto stray = run_cli({"experiment", "import", "--db", lab.db, (lab.dir.path / "six.csv").string(), "--out", "x.csv"});
  EXPECT_EQ(stray.exit_code, 2);
  EXPECT_NE(stray.err.find("--out: only with --template"), std::string::npos) << stray.err;
  const auto unknown = run_cli({"experiment", "import", "--template", "--db", lab.db, "--rig", "seven"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--rig: no rig 'seven'"), std::string::npos) << unknown.err;
}
