#pragma once
// Private helpers of the db sources: field validation that throws rigtwin::InputError naming the
// field, name-or-id lookup, and shortest round-trip number formatting.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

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

}  // namespace rigtwin::db::detail
