#pragma once
// Shared by the libFuzzer harnesses: the one exception a parser may throw for bad input is
// rigtwin::InputError (a clear message naming where). Anything else escaping — another exception
// type, a crash, a sanitizer report — is a finding. Build with scripts/run-fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "rigtwin/model/error.hpp"

namespace rigtwin::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `body`; InputError is the expected rejection of bad input, everything else propagates
/// (libFuzzer reports an uncaught exception as a crash with the input that caused it).
template <class F>
void expect_only_input_errors(F&& body) {
  try {
    body();
  } catch (const rigtwin::InputError&) {
  }
}

/// Calls `line` for every '\n'-separated line of `text` (the last may be unterminated).
template <class F>
void for_each_line(std::string_view text, F&& line) {
  while (!text.empty()) {
    const auto nl = text.find('\n');
    line(text.substr(0, nl));
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
}

}  // namespace rigtwin::fuzz
