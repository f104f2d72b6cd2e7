// See decimal_unit.hpp.
#include "rigtwin/daq/decimal_unit.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>


namespace rigtwin::daq {
namespace {

constexpr int cMaxExpShift = 100000;  // exponents beyond this are inf or 0 anyway

}  // namespace

std::optional<double> parse_decimal_in_unit(std::string_view inToken, int inUnitExp10) noexcept {
  // The strict syntax of model::parse_number, but a token out of a double's range in its own unit
  // (1e310 mm) may still be in range in SI: only the shifted value is judged.
  if (!inToken.empty() && inToken.front() == '+') inToken.remove_prefix(1);
  if (inToken.empty()) return std::nullopt;
  double parsed = 0.0;
  const char* token_end = inToken.data() + inToken.size();
  const auto [syntax_end, syntax_ec] = std::from_chars(inToken.data(), token_end, parsed);
  if (syntax_end != token_end || (syntax_ec != std::errc{} && syntax_ec != std::errc::result_out_of_range)) {
    return std::nullopt;
  }
  const std::optional<double> plain = syntax_ec == std::errc{} ? std::optional<double>(parsed) : std::nullopt;
  if (plain && (!std::isfinite(*plain) || inUnitExp10 == 0)) return plain;
  std::string_view mantissa = inToken;
  long long exponent = 0;
  if (const auto e = inToken.find_first_of("eE"); e != std::string_view::npos) {
    mantissa = inToken.substr(0, e);
    std::string_view exp_text = inToken.substr(e + 1);
    if (!exp_text.empty() && exp_text.front() == '+') exp_text.remove_prefix(1);
    const auto [p, ec] = std::from_chars(exp_text.data(), exp_text.data() + exp_text.size(), exponent);
    if (ec != std::errc{} || p != exp_text.data() + exp_text.size() || std::llabs(exponent) > cMaxExpShift) {
      return std::nullopt;  // an absurd exponent, as model::parse_number says
    }
  }
  exponent += inUnitExp10;
  // The mantissa as written with the shifted exponent: one correctly rounded conversion.
  std::string text;
  text.reserve(mantissa.size() + 24);
  text.append(mantissa);
  text += 'e';
  text += std::to_string(exponent);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ptr != text.data() + text.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::nullopt;  // out of range in SI too, as parse_number says
  return value;
}

void append_decimal_in_unit(std::string& out, double inValue_si, int inUnitExp10) {
  if (!std::isfinite(inValue_si)) return;
  // Shortest round-trip digits of the SI value: "-d.ddde-05".
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, inValue_si, std::chars_format::scientific);
  (void)ec;  // 64 bytes hold any double
  std::string_view s(buf, static_cast<std::size_t>(end - buf));
  const bool negative = s.front() == '-';
  if (negative) s.remove_prefix(1);
  const auto e = s.find('e');
  int exponent = 0;
  std::from_chars(s.data() + e + 1 + (s[e + 1] == '+' ? 1 : 0), s.data() + s.size(), exponent);
  std::string digits;
  for (const char c : s.substr(0, e)) {
    if (c != '.') digits += c;
  }
  exponent -= inUnitExp10;  // the value in the unit is digits[0].digits[1..] x 10^exponent
  if (negative) out += '-';
  const auto n = static_cast<int>(digits.size());
  if (digits == "0") {
    out += '0';
  } else if (exponent >= 16 || exponent < -7) {  // scientific, as to_chars would
    out += digits[0];
    if (n > 1) {
      out += '.';
      out.append(digits, 1);
    }
    out += 'e';
    out += std::to_string(exponent);
  } else if (exponent < 0) {  // 0.000ddd
    out += "0.";
    out.append(static_cast<std::size_t>(-exponent - 1), '0');
    out += digits;
  } else if (n <= exponent + 1) {  // ddd000
    out += digits;
    out.append(static_cast<std::size_t>(exponent + 1 - n), '0');
  } else {  // dd.ddd
    out.append(digits, 0, static_cast<std::size_t>(exponent + 1));
    out += '.';
    out.append(digits, static_cast<std::size_t>(exponent + 1));
  }
}

}  // namespace rigtwin::daq
