#pragma once
// CSV of any table or view of the project's file, by name (`rigtwin export table NAME`; the views
// for pandas, docs/schema.md "Views", are the ready-made tables to export): the header is
// the column names (which carry their units, docs/schema.md), numbers shortest round-trip,
// text quoted when needed, BLOBs as hex. The name is checked against sqlite_master first, so it
// is never spliced into SQL unchecked.
#include <iosfwd>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

/// The file's tables and views (not SQLite's own), sorted.
[[nodiscard]] std::vector<std::string> table_names(Connection& db);
/// Throws InputError("--table", "...") naming the tables there are when `table` is not one.
void export_table_csv(Connection& db, const std::string& table, std::ostream& out);

}  // namespace rigtwin::db
