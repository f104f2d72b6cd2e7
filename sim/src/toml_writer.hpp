#pragma once
// Writing TOML for the scene writer (the mirror of toml_reader.hpp): one `key = value` line per
// call, in the order called, tables as `[a.b]` / `[[a]]` headers. Doubles are written in the
// shortest form that reads back as the same bits (std::to_chars without a precision), always as
// a TOML float ("30.0", never "30", which TOML reads as an integer that may overflow).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim::detail {

/// The shortest round-trip decimal of inV as a TOML float: "2e-06", "0.3", "30.0", "inf", "nan".
[[nodiscard]] std::string toml_number(double inV);
/// A TOML basic string: quoted, with `"`, `\` and control characters escaped.
[[nodiscard]] std::string toml_string(std::string_view inS);

class TomlWriter {
 public:
  /// A comment line ("# " + inText).
  void comment(std::string_view inText);
  /// `[inHeader]` after a blank line.
  void table(std::string_view inHeader);
  /// `[[inHeader]]` after a blank line.
  void array_table(std::string_view inHeader);

  void number(std::string_view inKey, double inV);
  void integer(std::string_view inKey, std::int64_t inV);
  void boolean(std::string_view inKey, bool inV);
  void string(std::string_view inKey, std::string_view inV);
  /// Up to cPerLine numbers on one line; longer arrays one line of cPerLine per row.
  void numbers(std::string_view inKey, const std::vector<double>& inV);
  void vec3(std::string_view inKey, const Vec3& inV);
  void strings(std::string_view inKey, const std::vector<std::string>& inV);

  [[nodiscard]] const std::string& text() const noexcept { return mText; }

 private:
  static constexpr std::size_t cPerLine = 8;
  void line(std::string_view inKey, std::string_view inValue);
  std::string mText;
};

}  // namespace rigtwin::sim::detail
