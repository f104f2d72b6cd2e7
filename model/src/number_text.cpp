// See number_text.hpp.
#include "rigtwin/model/number_text.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace rigtwin::model {
namespace {

std::string_view without_plus(std::string_view t) noexcept {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars rejects a leading '+'
  return t;
}

}  // namespace

std::optional<double> parse_number(std::string_view token) noexcept {
  token = without_plus(token);
  if (token.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc{} || ptr != end) return std::nullopt;
  return value;
}

std::optional<double> parse_finite_number(std::string_view token) noexcept {
  const std::optional<double> v = parse_number(token);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_integer(std::string_view token) noexcept {
  token = without_plus(token);
  if (token.empty()) return std::nullopt;
  std::int64_t value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc{} || ptr != end) return std::nullopt;
  return value;
}

}  // namespace rigtwin::model
