#include "cli_util.hpp"

#include <charconv>
#include <cmath>
#include <iostream>

#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"

namespace rigtwin::app {

namespace {
std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }
}  // namespace

double parse_number(std::string_view text, std::string_view flag) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  const std::optional<double> parsed = model::parse_number(text);
  if (!parsed) throw InputError(std::string(flag), "expected a number, got " + quoted(text));
  const double value = *parsed;
  if (!std::isfinite(value)) {
    throw InputError(std::string(flag), "expected a finite number, got " + quoted(text));
  }
  return value;
}

std::vector<double> parse_number_list(std::string_view text, std::string_view flag) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find_first_of(", ", start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view item = text.substr(start, end - start);
    if (!item.empty()) {
      values.push_back(parse_number(item, std::string(flag) + "[" + std::to_string(values.size()) + "]"));
    }
    start = end + 1;
  }
  if (values.empty()) throw InputError(std::string(flag), "expected a comma-separated list of numbers");
  return values;
}

double require_positive(double value, std::string_view flag) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string(flag), "must be a finite number > 0, got " + std::to_string(value));
  }
  return value;
}

double require_non_negative(double value, std::string_view flag) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw InputError(std::string(flag), "must be a finite number >= 0, got " + std::to_string(value));
  }
  return value;
}

std::pair<double, double> parse_range(std::string_view text, std::string_view flag) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || text.find(':', colon + 1) != std::string_view::npos) {
    throw InputError(std::string(flag), "expected LO:HI, got '" + std::string(text) + "'");
  }
  const double lo = parse_number(text.substr(0, colon), flag);
  const double hi = parse_number(text.substr(colon + 1), flag);
  if (!(lo < hi)) throw InputError(std::string(flag), "expected LO < HI, got '" + std::string(text) + "'");
  return {lo, hi};
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (const char ch : text + ",") {
    if (ch == ',' || ch == ' ') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  return out;
}

std::string error_message_of(const InputError& e) { return std::string(e.what()).substr(e.where().size() + 2); }

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << '\n'; }

}  // namespace rigtwin::app
