#pragma once
// The one CSV quoting rule of db/'s exports (RFC 4180): a text cell is written as it is unless it
// holds a comma, a quote or a line break; then it is quoted, with each quote doubled.
#include <string>
#include <string_view>

namespace rigtwin::db::detail {

[[nodiscard]] inline std::string csv_text(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

}  // namespace rigtwin::db::detail
