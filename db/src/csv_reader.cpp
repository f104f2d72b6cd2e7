// The sheet reader of db/src/csv_reader.hpp.
#include "csv_reader.hpp"

#include <algorithm>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::db::detail {

namespace {

std::string trimmed(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

/// The delimiter of a header line: the most frequent of ',', ';', tab outside quotes (',' if none).
char detect_delimiter(std::string_view line) {
  std::size_t comma = 0, semicolon = 0, tab = 0;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    comma += c == ',';
    semicolon += c == ';';
    tab += c == '\t';
  }
  if (semicolon > comma && semicolon >= tab) return ';';
  if (tab > comma && tab > semicolon) return '\t';
  return ',';
}

/// Whether `s` is well-formed UTF-8 (RFC 3629: no overlongs, no surrogates, <= U+10FFFF).
bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xBF;
    if (c < 0x80) n = 0;
    else if (c >= 0xC2 && c <= 0xDF) n = 1;
    else if (c == 0xE0) n = 2, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) n = 2;
    else if (c == 0xED) n = 2, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) n = 2;
    else if (c == 0xF0) n = 3, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) n = 3;
    else if (c == 0xF4) n = 3, hi = 0x8F;
    else return false;
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return false;
    }
    i += n + 1;
  }
  return true;
}

}  // namespace

bool CsvRecord::blank() const {
  return std::all_of(cells.begin(), cells.end(), [](const std::string& c) { return c.empty(); });
}

CsvReader::CsvReader(std::istream& in, std::string file) : mIn(in), mFile(std::move(file)) {}

bool CsvReader::read_line(std::string& line) {
  if (!std::getline(mIn, line)) return false;
  ++mLine;
  if (mLine == 1 && line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // Excel's UTF-8 BOM
  if (!line.empty() && line.back() == '\r') line.pop_back();
  // Excel's plain "CSV" is the Windows code page: a note with "°" or "µ" would be stored as
  // bytes no other program reads back. Said once, with the line, instead.
  if (!valid_utf8(line))
    throw InputError(mFile + ":" + std::to_string(mLine),
                     "not UTF-8 text (save the sheet as \"CSV UTF-8\", or convert it: iconv -f cp1252 -t utf-8)");
  return true;
}

std::optional<CsvRecord> CsvReader::next() {
  std::string line;
  if (!read_line(line)) return std::nullopt;
  // The delimiter comes from the first line that is neither empty nor a '#' note (the header).
  if (mDelimiter == 0 && !line.empty() && !line.starts_with("#")) mDelimiter = detect_delimiter(line);
  const char delimiter = mDelimiter == 0 ? ',' : mDelimiter;
  CsvRecord rec;
  rec.line = mLine;
  std::string cell;
  bool quoted = false, was_quoted = false;
  std::size_t i = 0;
  for (;;) {
    if (i == line.size()) {
      if (!quoted) break;
      // A line break inside a quoted cell: the record goes on on the next line.
      std::string more;
      if (!read_line(more))
        throw InputError(mFile + ":" + std::to_string(rec.line), "unterminated quoted cell (a '\"' without its closing '\"')");
      cell += '\n';
      line = std::move(more);
      i = 0;
      continue;
    }
    const char c = line[i++];
    if (quoted) {
      if (c == '"' && i < line.size() && line[i] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"' && trimmed(cell).empty()) {
      quoted = was_quoted = true;
      cell.clear();
    } else if (c == delimiter) {
      rec.cells.push_back(was_quoted ? cell : trimmed(cell));
      cell.clear();
      was_quoted = false;
    } else {
      cell += c;
    }
  }
  rec.cells.push_back(was_quoted ? cell : trimmed(cell));
  return rec;
}

std::string column_letters(std::size_t index) {
  std::string s;
  for (std::size_t n = index + 1; n > 0; n = (n - 1) / 26) s.insert(s.begin(), static_cast<char>('A' + (n - 1) % 26));
  return s;
}

std::optional<double> sheet_number(std::string_view cell, char delimiter) {
  if (const auto v = model::parse_finite_number(cell)) return v;
  if (delimiter == ',' || std::count(cell.begin(), cell.end(), ',') != 1 || cell.find('.') != std::string_view::npos)
    return std::nullopt;
  std::string dotted(cell);
  std::replace(dotted.begin(), dotted.end(), ',', '.');
  return model::parse_finite_number(dotted);
}

}  // namespace rigtwin::db::detail
