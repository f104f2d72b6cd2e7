#pragma once
// Checks of a record against the database before it is written (predictions, calibrations): a
// referenced row exists, a JSON text is valid. Errors name the field, as validate.hpp's do.
#include <cstdint>
#include <optional>
#include <string>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::db::detail {

/// InputError(field, "must be valid JSON") unless SQLite's json_valid accepts `text`.
inline void require_json(Connection& db, const std::string& text, const std::string& field) {
  Statement st = db.prepare("SELECT json_valid(?)");
  st.bind(1, text);
  if (!st.step() || st.column_int64(0) != 1) throw InputError(field, "must be valid JSON");
}

/// InputError(field, "<table> has no row N") unless `table` (one of our own table names, never
/// user text) has a row with that id; nothing to check for an empty id.
inline void require_id(Connection& db, const char* table, std::optional<std::int64_t> id, const std::string& field) {
  if (!id) return;
  Statement st = db.prepare(std::string("SELECT 1 FROM ") + table + " WHERE id = ?");
  st.bind(1, *id);
  if (!st.step()) throw InputError(field, std::string(table) + " has no row " + std::to_string(*id));
}

}  // namespace rigtwin::db::detail
