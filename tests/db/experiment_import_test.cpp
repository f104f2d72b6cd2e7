// The lab sheet import (issue 18): every row checked before anything is stored, problems named by
// line and column, the same sheet imported twice adds nothing, and the quirks of sheets exported
// by Excel and LibreOffice (BOM, CRLF, ';' with decimal commas, quoted notes with line breaks).
#include "rigtwin/db/experiment_import.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/density.hpp"
#include "rigtwin/model/error.hpp"

using namespace rigtwin::db;

namespace {

struct SheetLab {
  Connection db = open_database(":memory:");
  SheetLab() {
    Powder p;
    p.name = "316L-30";
    p.material_key = "316L";
    p.psd_kind = PsdKind::gaussian;
    p.psd_mean_m = 30e-6;
    p.psd_std_m = 6e-6;
    add_powder(db, p);
    add_container(db, Container{0, "cyl50", 50e-3, 100e-3, 0.05e-3, ""});
  }
  std::int64_t count(const char* table) {
    Statement st = db.prepare(std::string("SELECT count(*) FROM ") + table);
    st.step();
    return st.column_int64(0);
  }
  ImportResult import(const std::string& text, bool dry_run = false) {
    std::istringstream in(text);
    return import_experiments_csv(db, in, "lab.csv", dry_run);
  }
};

std::string sheet_header(char d = ',') {
  std::string h = "powder,container,mass_g";
  for (int k = 1; k <= 10; ++k) h += ",height_before_" + std::to_string(k) + "_mm";
  for (int k = 1; k <= 10; ++k) h += ",height_after_" + std::to_string(k) + "_mm";
  h += ",inverter_hz_x,eccentric_x,duration_s,operator,note,time";
  if (d != ',')
    for (char& c : h)
      if (c == ',') c = d;
  return h + "\n";
}

/// A row: mass, the ten before heights around `before`, after around `after`, a note.
std::string sheet_row(const std::string& mass, double before, double after, const std::string& note = "",
                const std::string& time = "2026-12-01 09:30") {
  std::string r = "316L-30,cyl50," + mass;
  for (int k = 0; k < 10; ++k) r.append(",").append(std::to_string(before + 0.1 * (k % 3)));
  for (int k = 0; k < 10; ++k) r.append(",").append(std::to_string(after + 0.1 * (k % 2)));
  r.append(",30,2,600,A. Tester,").append(note).append(",").append(time).append("\n");
  return r;
}

}  // namespace

TEST(ExperimentImport, GoodSheetStoresEveryRowWithTheSameDensitiesAsAdd) {
  SheetLab lab;
  const auto r = lab.import(sheet_header() + sheet_row("500", 52.0, 46.0) + sheet_row("499.5", 51.5, 45.5, "\"second, with a comma\""));
  ASSERT_TRUE(r.problems.empty()) << r.problems.front().message;
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.added(), 2u);
  const Experiment e = get_experiment(lab.db, r.rows[1].experiment_id);
  EXPECT_DOUBLE_EQ(e.powder_mass_kg, 0.4995);
  EXPECT_EQ(e.note, "second, with a comma");
  EXPECT_EQ(e.created_at, "2026-12-01T09:30:00.000Z");
  EXPECT_DOUBLE_EQ(e.inverter_frequency_hz[0], 30.0);
  EXPECT_DOUBLE_EQ(e.eccentric_setting[0], 2.0);
  ASSERT_EQ(e.phases.size(), 2u);
  // The same experiment typed with `experiment add` gives the same Eq. 8 numbers.
  ExperimentInput in;
  in.powder = "316L-30";
  in.container = "cyl50";
  in.powder_mass_kg = 0.4995;
  in.inverter_frequency_hz = {30, 0, 0};
  in.eccentric_setting = {2, 0, 0};
  in.vibration_duration_s = 600;
  in.heights_before_m = e.phases[0].heights_m;
  in.heights_after_m = e.phases[1].heights_m;
  const Experiment typed = get_experiment(lab.db, add_experiment(lab.db, in));
  EXPECT_DOUBLE_EQ(typed.phases[1].density.packing_density, e.phases[1].density.packing_density);
  EXPECT_DOUBLE_EQ(typed.phases[1].density.standard_uncertainty, e.phases[1].density.standard_uncertainty);
  EXPECT_NEAR(e.phases[0].heights_m[1], 0.0516, 1e-12);  // 51.5 + 0.1
}

TEST(ExperimentImport, TheSameSheetAgainAddsNothingAndANewRowIsAdded) {
  SheetLab lab;
  const std::string sheet = sheet_header() + sheet_row("500", 52.0, 46.0) + sheet_row("499.5", 51.5, 45.5);
  const auto first = lab.import(sheet);
  ASSERT_EQ(first.added(), 2u);
  const auto again = lab.import(sheet);
  ASSERT_TRUE(again.problems.empty());
  EXPECT_EQ(again.added(), 0u);
  EXPECT_EQ(again.skipped(), 2u);
  EXPECT_EQ(again.rows[0].experiment_id, first.rows[0].experiment_id);
  EXPECT_EQ(lab.count("experiments"), 2);
  // The same values written differently ("500.0", "52.00") are the same row; a third row is new.
  std::string reformatted = sheet_row("500.0", 52.0, 46.0);
  reformatted.replace(reformatted.find("52.000000"), 9, "52.00");
  const auto grown = lab.import(sheet_header() + reformatted + sheet_row("499.5", 51.5, 45.5) + sheet_row("501", 52.2, 46.1));
  ASSERT_TRUE(grown.problems.empty()) << grown.problems.front().message;
  EXPECT_EQ(grown.added(), 1u);
  EXPECT_EQ(grown.skipped(), 2u);
  EXPECT_EQ(lab.count("experiments"), 3);
}

TEST(ExperimentImport, EveryProblemIsReportedWithItsLineAndColumnAndNothingIsStored) {
  SheetLab lab;
  std::string bad_number = sheet_row("5OO", 52.0, 46.0);                       // line 3: mass_g (C)
  std::string unknown_powder = sheet_row("500", 52.0, 46.0);                   // line 4: powder (A)
  unknown_powder.replace(0, 7, "bronze9");
  std::string hole = sheet_row("500", 51.0, 46.0);                             // line 5: height_before_4_mm (G)
  hole.replace(hole.find(",51.000000,51.100000,51.200000,51.000000") + 30, 10, ",");
  std::string too_tall = sheet_row("500", 52.0, 146.0);                        // line 6: height_after_1_mm (N)
  const auto r = lab.import(sheet_header() + sheet_row("500", 52.0, 46.0) + bad_number + unknown_powder + hole + too_tall +
                            sheet_row("500", 52.0, 46.0, "", "2026-02-30"));     // line 7: time (AC)
  ASSERT_EQ(r.problems.size(), 5u);
  EXPECT_TRUE(r.rows.empty());
  EXPECT_EQ(lab.count("experiments"), 0);
  EXPECT_EQ(lab.count("experiment_imports"), 0);
  EXPECT_EQ(r.problems[0].line, 3u);
  EXPECT_EQ(r.problems[0].column, "mass_g (C)");
  EXPECT_NE(r.problems[0].message.find("'5OO'"), std::string::npos);
  EXPECT_EQ(r.problems[1].line, 4u);
  EXPECT_EQ(r.problems[1].column, "powder (A)");
  EXPECT_NE(r.problems[1].message.find("bronze9"), std::string::npos);
  EXPECT_EQ(r.problems[2].line, 5u);
  EXPECT_EQ(r.problems[2].column, "height_before_4_mm (G)");
  EXPECT_EQ(r.problems[3].line, 6u);
  EXPECT_EQ(r.problems[3].column, "height_after_1_mm (N)");
  EXPECT_NE(r.problems[3].message.find("exceeds the container"), std::string::npos);
  EXPECT_EQ(r.problems[4].line, 7u);
  EXPECT_EQ(r.problems[4].column, "time (AC)");
}

TEST(ExperimentImport, ADuplicateRowWithinTheSheetIsAProblem) {
  SheetLab lab;
  const auto r = lab.import(sheet_header() + sheet_row("500", 52.0, 46.0) + sheet_row("501", 52.0, 46.0) + sheet_row("500", 52.0, 46.0));
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].line, 4u);
  EXPECT_NE(r.problems[0].message.find("row 2"), std::string::npos);
  EXPECT_EQ(lab.count("experiments"), 0);
}

TEST(ExperimentImport, DryRunChecksEverythingAndStoresNothing) {
  SheetLab lab;
  const auto r = lab.import(sheet_header() + sheet_row("500", 52.0, 46.0), true);
  EXPECT_TRUE(r.problems.empty());
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].experiment_id, 0);
  EXPECT_EQ(lab.count("experiments"), 0);
  EXPECT_EQ(lab.count("experiment_imports"), 0);
  const auto bad = lab.import(sheet_header() + sheet_row("-1", 52.0, 46.0), true);
  ASSERT_EQ(bad.problems.size(), 1u);
  EXPECT_EQ(bad.problems[0].column, "mass_g (C)");
}

TEST(ExperimentImport, ExcelQuirksBomCrlfSemicolonsDecimalCommasAndLineBreaksInNotes) {
  SheetLab lab;
  std::string r1 = sheet_row("500", 52.0, 46.0, "\"two\nlines; \"\"quoted\"\" at 80 \xC2\xB0" "C, 30 \xC2\xB5m\"");
  std::string sheet = "\xEF\xBB\xBF# exported from the lab's workbook\n" + sheet_header(';') + r1;
  // To ';' with decimal commas, CRLF line ends.
  std::string out;
  bool quoted = false;
  for (char c : sheet) {
    if (c == '"') quoted = !quoted;
    if (!quoted && c == ',') c = ';';
    else if (!quoted && c == '.') c = ',';
    if (c == '\n' && !quoted) out += '\r';
    out += c;
  }
  const auto r = lab.import(out + ";;;;\r\n");
  ASSERT_TRUE(r.problems.empty()) << r.problems.front().column << ": " << r.problems.front().message;
  ASSERT_EQ(r.rows.size(), 1u);
  const Experiment e = get_experiment(lab.db, r.rows[0].experiment_id);
  EXPECT_EQ(e.note, "two\nlines; \"quoted\" at 80 \xC2\xB0" "C, 30 \xC2\xB5m");
  EXPECT_NEAR(e.phases[0].heights_m[1], 0.0521, 1e-12);
  EXPECT_EQ(e.operator_name, "A, Tester");  // the '.' became a decimal comma too: text is kept as written
}

TEST(ExperimentImport, HeaderProblemsNameTheFileLineAndColumn) {
  SheetLab lab;
  const auto expect_error = [&](const std::string& text, const std::string& part) {
    try {
      (void)lab.import(text);
      ADD_FAILURE() << "no error for: " << text.substr(0, 60);
    } catch (const rigtwin::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_EQ(e.where().rfind("lab.csv", 0), 0u) << e.what();
    }
  };
  expect_error("", "no header");
  expect_error("powder,container,height_before_1_mm\n", "missing column 'mass_g'");
  expect_error("powder,container,mass_g,height_before_1_mm,mass_kg\n", "column E 'mass_kg': unknown column");
  expect_error("powder,container,mass_g,height_before_1_mm,mass_g\n", "appears twice");
  expect_error("powder,container,mass_g,height_before_1_mm,height_before_3_mm\n", "height_before_2_mm");
  expect_error(sheet_header() + "316L-30,cyl50,\"500\n", "lab.csv:2: unterminated");
  // Excel's plain "CSV" on Windows: cp1252, where "°" is the single byte 0xB0.
  expect_error(sheet_header() + sheet_row("500", 52.0, 46.0, "dried at 80 \xB0" "C"), "lab.csv:2: not UTF-8");
  expect_error(sheet_header() + sheet_row("500", 52.0, 46.0, "overlong \xC0\xAF"), "lab.csv:2: not UTF-8");
  expect_error(sheet_header() + sheet_row("500", 52.0, 46.0, "cut \xE2\x82"), "lab.csv:2: not UTF-8");
  EXPECT_EQ(lab.count("experiments"), 0);
}

TEST(ExperimentImport, TemplateImportsAsAnEmptySheetAndListsEveryColumn) {
  SheetLab lab;
  std::ostringstream t;
  write_import_template(t, 10);
  const auto r = lab.import(t.str());
  EXPECT_TRUE(r.problems.empty());
  EXPECT_TRUE(r.rows.empty());
  for (const auto& c : import_columns(10)) EXPECT_NE(t.str().find(c.name), std::string::npos) << c.name;
  // A filled-in template row imports.
  std::string filled = t.str();
  for (const auto& c : import_columns(10)) {
    const std::string v = c.name == "powder"      ? "316L-30"
                          : c.name == "container" ? "cyl50"
                          : c.name == "mass_g"    ? "500"
                          : c.name.starts_with("height_before_") ? "52"
                          : c.name == "duration_s" ? "600"
                                                   : "";
    filled += (c.name == "powder" ? "" : ",") + v;
  }
  filled += "\n";
  const auto one = lab.import(filled);
  ASSERT_TRUE(one.problems.empty()) << one.problems.front().column << ": " << one.problems.front().message;
  EXPECT_EQ(one.added(), 1u);
}

TEST(UtcTime, LabFormsNormaliseToUtcAndImpossibleDatesAreRefused) {
  EXPECT_EQ(normalize_utc_time("2026-12-14", "t"), "2026-12-14T00:00:00.000Z");
  EXPECT_EQ(normalize_utc_time("2026-12-14 09:30", "t"), "2026-12-14T09:30:00.000Z");
  EXPECT_EQ(normalize_utc_time("2026-12-14T09:30:05.25Z", "t"), "2026-12-14T09:30:05.250Z");
  EXPECT_EQ(normalize_utc_time("2026-12-14T10:30:05+01:00", "t"), "2026-12-14T09:30:05.000Z");
  EXPECT_EQ(normalize_utc_time("2027-01-01T00:30:00+0100", "t"), "2026-12-31T23:30:00.000Z");
  EXPECT_EQ(normalize_utc_time("2024-02-29T23:00:00-02:00", "t"), "2024-03-01T01:00:00.000Z");
  for (const char* bad : {"2026-02-29", "2026-13-01", "14.12.2026", "2026-12-14 25:00", "2026-12-14T09:30x", "2026-12"})
    EXPECT_THROW((void)normalize_utc_time(bad, "t"), rigtwin::InputError) << bad;
}
