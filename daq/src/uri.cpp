// Source URI parsing.
#include "rigtwin/daq/uri.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decode(std::string_view text, std::string_view where) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    const int hi = i + 2 < text.size() ? hex_digit(text[i + 1]) : -1;
    const int lo = i + 2 < text.size() ? hex_digit(text[i + 2]) : -1;
    if (hi < 0 || lo < 0) throw InputError(std::string(where), fmt::format("bad %-escape in '{}'", text));
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parse_query(std::string_view query, std::string_view where) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t start = 0;
  while (start <= query.size()) {
    auto end = query.find_first_of("&;", start);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view item = query.substr(start, end - start);
    if (!item.empty()) {
      const auto eq = item.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        throw InputError(std::string(where), fmt::format("expected key=value, got '{}'", item));
      }
      out.emplace_back(percent_decode(item.substr(0, eq), where), percent_decode(item.substr(eq + 1), where));
    }
    start = end + 1;
  }
  return out;
}

SourceUri parse_source_uri(std::string_view uri) {
  SourceUri u;
  u.text = std::string(uri);
  const auto colon = uri.find(':');
  if (colon == std::string_view::npos || colon == 0) {
    throw InputError("--source", fmt::format("expected scheme:target (serial:, tcp:, replay:, virtual:), got '{}'", uri));
  }
  u.scheme = std::string(uri.substr(0, colon));
  std::string_view rest = uri.substr(colon + 1);
  const auto question = rest.find('?');
  u.target = percent_decode(rest.substr(0, question), "--source");
  if (question != std::string_view::npos) u.query = parse_query(rest.substr(question + 1), "--source");
  return u;
}

std::optional<std::string> SourceUri::get(std::string_view key) const {
  for (const auto& [k, v] : query) {
    if (k == key) return v;
  }
  return std::nullopt;
}

std::string SourceUri::get_or(std::string_view key, std::string_view fallback) const {
  auto v = get(key);
  return v ? *v : std::string(fallback);
}

std::string SourceUri::where(std::string_view key) const { return fmt::format("{}:?{}", scheme, key); }

std::optional<double> SourceUri::number(std::string_view key) const {
  const auto v = get(key);
  if (!v) return std::nullopt;
  const auto d = parse_double(trim(*v));
  if (!d || !std::isfinite(*d)) throw InputError(where(key), fmt::format("expected a number, got '{}'", *v));
  return d;
}

double SourceUri::number(std::string_view key, double fallback) const { return number(key).value_or(fallback); }

void SourceUri::require_known(std::initializer_list<std::string_view> known) const {
  for (const auto& [k, v] : query) {
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (auto name : known) list += (list.empty() ? "" : ", ") + std::string(name);
      throw InputError(where(k), fmt::format("unknown option '{}' for {}: (known: {})", k, scheme, list));
    }
  }
}

}  // namespace rigtwin::daq
