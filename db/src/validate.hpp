#pragma once
// Private helpers of the db sources: field validation that throws rigtwin::InputError naming the
// field, name-or-id lookup, and shortest round-trip number formatting.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::db::detail {

inline std::string fmt_num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline double require_positive(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v > 0.0)) throw InputError(field, "must be > 0, got " + fmt_num(v));
  return v;
}

inline double require_non_negative(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0.0) throw InputError(field, "must be >= 0, got " + fmt_num(v));
  return v;
}

/// A value for a nullable REAL column: NaN and infinities are stored as NULL ("not measurable").
inline std::optional<double> finite_or_null(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

inline double require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw InputError(field, "must be a finite number, got " + fmt_num(v));
  return v;
}

inline void require_name(const std::string& name, const std::string& field) {
  if (name.empty()) throw InputError(field, "must not be empty");
}

/// A decimal id ("12") or nothing.
inline std::optional<std::int64_t> as_id(std::string_view text) {
  if (text.empty() || text.front() == '+') return std::nullopt;  // a name that starts with '+'
  const std::optional<std::int64_t> v = model::parse_integer(text);
  if (!v || *v <= 0) return std::nullopt;
  return v;
}

/// The first ten names of `table` (rigs, powders, containers) for an error's "known: ..." list;
/// `none` when the table is empty. `table` is one of the code's own names, never user input.
inline std::string known_names(Connection& db, const char* table, const char* none = "none yet") {
  Statement st = db.prepare(std::string("SELECT name FROM ") + table + " ORDER BY id LIMIT 10");
  std::string names;
  while (st.step()) names += (names.empty() ? "" : ", ") + st.column_text(0);
  return names.empty() ? none : names;
}

}  // namespace rigtwin::db::detail
