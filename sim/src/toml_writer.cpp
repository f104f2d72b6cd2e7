// TOML writing for the scene writer (toml_writer.hpp).
#include "toml_writer.hpp"

#include <charconv>
#include <cstdio>
#include <system_error>

namespace rigtwin::sim::detail {

std::string toml_number(double inV) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, inV);
  std::string s = ec == std::errc{} ? std::string(buf, end) : std::string("nan");
  // Digits alone ("30", "-0", "123456789012345680000") would read as a TOML integer.
  if (s.find_first_not_of("-0123456789") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(std::string_view inS) {
  std::string out = "\"";
  for (const char c : inS) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04X", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += esc;
        } else {
          out += c;  // UTF-8 passes through unchanged
        }
    }
  }
  return out + "\"";
}

void TomlWriter::comment(std::string_view inText) {
  mText += "# ";
  mText += inText;
  mText += '\n';
}
void TomlWriter::table(std::string_view inHeader) {
  mText += "\n[";
  mText += inHeader;
  mText += "]\n";
}
void TomlWriter::array_table(std::string_view inHeader) {
  mText += "\n[[";
  mText += inHeader;
  mText += "]]\n";
}
void TomlWriter::line(std::string_view inKey, std::string_view inValue) {
  mText += inKey;
  mText += " = ";
  mText += inValue;
  mText += '\n';
}
void TomlWriter::number(std::string_view inKey, double inV) { line(inKey, toml_number(inV)); }
void TomlWriter::integer(std::string_view inKey, std::int64_t inV) { line(inKey, std::to_string(inV)); }
void TomlWriter::boolean(std::string_view inKey, bool inV) { line(inKey, inV ? "true" : "false"); }
void TomlWriter::string(std::string_view inKey, std::string_view inV) { line(inKey, toml_string(inV)); }

void TomlWriter::numbers(std::string_view inKey, const std::vector<double>& inV) {
  const bool wrap = inV.size() > cPerLine;
  std::string v = "[";
  for (std::size_t k = 0; k < inV.size(); ++k) {
    if (wrap && k % cPerLine == 0) v += "\n  ";
    v += toml_number(inV[k]);
    if (k + 1 < inV.size()) v += (wrap && (k + 1) % cPerLine == 0) ? "," : ", ";
  }
  line(inKey, v + (wrap ? "\n]" : "]"));
}
void TomlWriter::vec3(std::string_view inKey, const Vec3& inV) { numbers(inKey, {inV.x, inV.y, inV.z}); }
void TomlWriter::strings(std::string_view inKey, const std::vector<std::string>& inV) {
  std::string v = "[";
  for (std::size_t k = 0; k < inV.size(); ++k) v += (k ? ", " : "") + toml_string(inV[k]);
  line(inKey, v + "]");
}

}  // namespace rigtwin::sim::detail
