// db::normalize_utc_time (experiments.hpp): the forms a lab sheet or a person writes a time in,
// read strictly (every character accounted for, the calendar checked) and written back in
// utc_now_iso8601()'s one form, so stored times sort and compare as text.
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::db {

namespace {

constexpr const char* cForms =
    "expected a UTC time as YYYY-MM-DD, YYYY-MM-DD HH:MM[:SS[.fff]] or ISO 8601 "
    "YYYY-MM-DDTHH:MM[:SS[.fff]][Z|+HH:MM]";

/// Reads exactly `n` digits at `pos`; false if any is not a digit.
bool digits(std::string_view s, std::size_t& pos, std::size_t n, int& out) {
  if (pos + n > s.size()) return false;
  out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[pos + i];
    if (c < '0' || c > '9') return false;
    out = out * 10 + (c - '0');
  }
  pos += n;
  return true;
}

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static constexpr std::array<int, 12> cDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : cDays[static_cast<std::size_t>(m - 1)];
}

// Howard Hinnant's days_from_civil / civil_from_days: proleptic Gregorian <-> days since epoch.
std::int64_t days_from_civil(std::int64_t y, int m, int d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153u * static_cast<unsigned>(m + (m > 2 ? -3 : 9)) + 2u) / 5u + static_cast<unsigned>(d) - 1u;
  const unsigned doe = yoe * 365u + yoe / 4u - yoe / 100u + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

void civil_from_days(std::int64_t z, int& y, int& m, int& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460u + doe / 36524u - doe / 146096u) / 365u;
  const unsigned doy = doe - (365u * yoe + yoe / 4u - yoe / 100u);
  const unsigned mp = (5u * doy + 2u) / 153u;
  d = static_cast<int>(doy - (153u * mp + 2u) / 5u + 1u);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2));
}

}  // namespace

std::string normalize_utc_time(std::string_view text, const std::string& field) {
  const auto bad = [&]() -> InputError { return InputError(field, std::string(cForms) + ", got '" + std::string(text) + "'"); };
  std::size_t pos = 0;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, sec = 0, ms = 0;
  if (!digits(text, pos, 4, y) || pos >= text.size() || text[pos++] != '-' || !digits(text, pos, 2, mo) ||
      pos >= text.size() || text[pos++] != '-' || !digits(text, pos, 2, d))
    throw bad();
  if (mo < 1 || mo > 12 || d < 1 || d > days_in_month(y, mo))
    throw InputError(field, "no such date: '" + std::string(text) + "'");
  int offset_min = 0;
  if (pos < text.size()) {
    if (text[pos] != 'T' && text[pos] != ' ') throw bad();
    ++pos;
    if (!digits(text, pos, 2, h) || pos >= text.size() || text[pos++] != ':' || !digits(text, pos, 2, mi)) throw bad();
    if (pos < text.size() && text[pos] == ':') {
      ++pos;
      if (!digits(text, pos, 2, sec)) throw bad();
      if (pos < text.size() && text[pos] == '.') {
        ++pos;
        // Fractions to the millisecond, rounded down (a sheet's time is not that exact anyway).
        std::size_t n = 0;
        int scale = 100;
        while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
          if (n < 3) ms += (text[pos] - '0') * scale;
          scale /= 10;
          ++pos;
          ++n;
        }
        if (n == 0) throw bad();
      }
    }
    if (h > 23 || mi > 59 || sec > 59) throw InputError(field, "no such time of day: '" + std::string(text) + "'");
    if (pos < text.size() && text[pos] == 'Z') {
      ++pos;
    } else if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) {
      const int sign = text[pos++] == '+' ? 1 : -1;
      int oh = 0, om = 0;
      if (!digits(text, pos, 2, oh)) throw bad();
      if (pos < text.size() && text[pos] == ':') ++pos;
      if (!digits(text, pos, 2, om) || oh > 14 || om > 59) throw bad();
      offset_min = sign * (oh * 60 + om);
    }
  }
  if (pos != text.size()) throw bad();
  // To UTC: local = UTC + offset.
  std::int64_t minutes = days_from_civil(y, mo, d) * 1440 + h * 60 + mi - offset_min;
  const std::int64_t days = minutes >= 0 ? minutes / 1440 : -((-minutes + 1439) / 1440);
  minutes -= days * 1440;
  civil_from_days(days, y, mo, d);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", y, mo, d, static_cast<int>(minutes / 60),
                static_cast<int>(minutes % 60), sec, ms);
  return buf;
}

}  // namespace rigtwin::db
