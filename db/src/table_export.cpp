// Generic table CSV export (see table_export.hpp).
#include "rigtwin/db/table_export.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "csv_cell.hpp"
#include "validate.hpp"

namespace rigtwin::db {

std::vector<std::string> table_names(Connection& db) {
  Statement st = db.prepare("SELECT name FROM sqlite_master WHERE type IN ('table', 'view') AND name NOT LIKE 'sqlite_%' ORDER BY name");
  std::vector<std::string> out;
  while (st.step()) out.push_back(st.column_text(0));
  return out;
}

void export_table_csv(Connection& db, const std::string& table, std::ostream& out) {
  const auto names = table_names(db);
  if (std::find(names.begin(), names.end(), table) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("--table", "no table or view '" + table + "'; the file has: " + list);
  }
  // The name is one of the file's own tables (checked above), quoted as an identifier. The raw
  // statement gives the column names and value types, which Statement does not expose.
  const std::string sql = "SELECT * FROM \"" + table + "\"";
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &raw, nullptr);
  if (rc != SQLITE_OK) db.fail(rc, "export " + table);
  struct Finalize {
    sqlite3_stmt* s;
    ~Finalize() { sqlite3_finalize(s); }
  } guard{raw};
  const int nc = sqlite3_column_count(raw);
  for (int c = 0; c < nc; ++c) out << (c ? "," : "") << sqlite3_column_name(raw, c);
  out << '\n';
  while (sqlite3_step(raw) == SQLITE_ROW) {
    for (int c = 0; c < nc; ++c) {
      if (c) out << ',';
      switch (sqlite3_column_type(raw, c)) {
        case SQLITE_NULL: break;
        case SQLITE_INTEGER: out << sqlite3_column_int64(raw, c); break;
        case SQLITE_FLOAT: out << detail::fmt_num(sqlite3_column_double(raw, c)); break;
        case SQLITE_BLOB: {
          const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(raw, c));
          const int n = sqlite3_column_bytes(raw, c);
          char h[3];
          for (int i = 0; i < n; ++i) {
            std::snprintf(h, sizeof h, "%02x", p[i]);
            out << h;
          }
          break;
        }
        default: {
          const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(raw, c));
          const std::string s = t ? t : "";
          out << detail::csv_text(s);
        }
      }
    }
    out << '\n';
  }
}

}  // namespace rigtwin::db
