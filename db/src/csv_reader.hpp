#pragma once
// Private to db/: an RFC 4180 reader for the sheets labs export from Excel or LibreOffice —
// quoted cells (with doubled quotes and line breaks inside), \n or \r\n, a UTF-8 byte-order mark,
// and the delimiter found from the header line (',' or, as European locales write it, ';' or a
// tab; then a decimal comma is a number too: see sheet_number). Each record keeps the 1-based
// line it starts on, which is the row number the spreadsheet shows.
#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rigtwin::db::detail {

struct CsvRecord {
  std::size_t line = 0;             ///< 1-based line the record starts on
  std::vector<std::string> cells;   ///< unquoted; unquoted cells trimmed of spaces
  [[nodiscard]] bool blank() const; ///< every cell empty (a sheet's trailing ",,,," rows)
};

class CsvReader {
 public:
  /// `file` names errors ("lab.csv:7: unterminated quoted cell").
  CsvReader(std::istream& in, std::string file);
  /// The next record; std::nullopt at the end. Throws InputError("file:line", ...) for an
  /// unterminated quote. The first line that is not empty or a '#' note fixes the delimiter.
  [[nodiscard]] std::optional<CsvRecord> next();
  [[nodiscard]] char delimiter() const noexcept { return mDelimiter; }

 private:
  bool read_line(std::string& line);
  std::istream& mIn;
  std::string mFile;
  std::size_t mLine = 0;
  char mDelimiter = 0;
};

/// Spreadsheet column letters of a 0-based index: 0 -> "A", 26 -> "AA".
[[nodiscard]] std::string column_letters(std::size_t index);

/// A number as a sheet writes it: strict (model::parse_finite_number), and with a decimal comma
/// ("12,5") when the sheet's delimiter is not a comma.
[[nodiscard]] std::optional<double> sheet_number(std::string_view cell, char delimiter);

}  // namespace rigtwin::db::detail
