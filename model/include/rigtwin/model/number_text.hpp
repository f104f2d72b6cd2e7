#pragma once
// The one strict number parser of rigtwin: a token is a number only if all of it is (no
// trailing text, no spaces, an optional leading '+'), read locale-independently with
// std::from_chars, so "1,5", "12abc" or " 3" are never half-read. Every reader (CLI flags, log
// lines, scene and data files, database ids) calls these and adds its own message naming the
// flag, field or file:line.
#include <cstdint>
#include <optional>
#include <string_view>

namespace rigtwin::model {

/// The double the whole token spells ("inf" and "nan" included: callers that need a finite
/// value check std::isfinite); std::nullopt otherwise.
[[nodiscard]] std::optional<double> parse_number(std::string_view inToken) noexcept;
/// The same for a finite value only.
[[nodiscard]] std::optional<double> parse_finite_number(std::string_view inToken) noexcept;
/// A signed decimal integer that fits in 64 bits.
[[nodiscard]] std::optional<std::int64_t> parse_integer(std::string_view inToken) noexcept;

}  // namespace rigtwin::model
