#pragma once
// A lab's experiment sheet into the store (issue 18 "The lab's daily work"): one row per
// experiment in lab units (g, mm, Hz; the columns are import_columns(), documented in
// docs/experiments.md), every row checked — names, numbers, Eq. 8 — before anything is written,
// all in one transaction: one bad row and nothing is stored. Each imported row is remembered by
// its values (experiment_imports.row_key), so importing the same sheet again adds nothing.
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

struct ImportColumn {
  std::string name;         ///< header text, e.g. "mass_g" or "height_before_1_mm"
  bool required = false;
  std::string description;  ///< unit, default and meaning
};

/// The sheet's columns in the template's order, heights numbered 1..heights_per_phase.
[[nodiscard]] std::vector<ImportColumn> import_columns(int heights_per_phase = 10);

/// A template sheet: `#` lines describing each column, then the header.
void write_import_template(std::ostream& out, int heights_per_phase = 10);

struct ImportProblem {
  std::size_t line = 0;  ///< the sheet's 1-based line (the row number a spreadsheet shows)
  std::string column;    ///< header name ("mass_g") with its letter, or "" for the whole row
  std::string message;   ///< what was wrong and what was expected
};

struct ImportedRow {
  std::size_t line = 0;
  std::int64_t experiment_id = 0;  ///< the new experiment, or the earlier import it matches
  bool already_imported = false;   ///< the same row was imported before: nothing added
};

struct ImportResult {
  std::string file;
  bool dry_run = false;
  std::vector<ImportedRow> rows;        ///< every data row, in sheet order (when no problems)
  std::vector<ImportProblem> problems;  ///< empty if the sheet was stored (or would be)
  [[nodiscard]] std::size_t added() const;
  [[nodiscard]] std::size_t skipped() const;
};

/// Checks every row of the sheet in `in` and, if all are good and !dry_run, stores them in one
/// transaction. Problems with single cells or rows are collected (every one, in sheet order),
/// and then nothing is written; problems that make the rest unreadable (no header, an unknown
/// or duplicate column, an unterminated quote) throw InputError naming "file:line".
/// A dry run rolls back even a good sheet; its rows' experiment_id are 0 for new rows.
[[nodiscard]] ImportResult import_experiments_csv(Connection& db, std::istream& in, const std::string& file,
                                                  bool dry_run = false);

}  // namespace rigtwin::db
