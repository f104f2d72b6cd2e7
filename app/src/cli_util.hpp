#pragma once
// Small helpers shared by the subcommands: strict number parsing that names the flag, list
// parsing, and JSON printing. Units are in every flag and key (`--mass-g`, `speed_rpm`).
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rigtwin {
class InputError;
}

namespace rigtwin::app {

/// Parses a finite double; throws rigtwin::InputError(flag, "expected a number, got 'x'").
double parse_number(std::string_view text, std::string_view flag);
/// Parses "1.0,2,3" (commas and/or spaces); each element named "flag[i]" in errors.
std::vector<double> parse_number_list(std::string_view text, std::string_view flag);
/// "a,b c" -> {"a", "b", "c"}: names separated by commas and/or spaces, empty ones dropped.
std::vector<std::string> split_names(const std::string& text);
/// Throws InputError(flag, "must be > 0, got v") unless v > 0 and finite.
double require_positive(double value, std::string_view flag);
double require_non_negative(double value, std::string_view flag);

/// Parses "LO:HI" (two numbers, LO < HI); throws InputError(flag, ...) saying what was expected.
std::pair<double, double> parse_range(std::string_view text, std::string_view flag);

/// An InputError's message without its "where: " prefix (to throw it again under a flag's name).
std::string error_message_of(const InputError& e);

/// Prints `j` on stdout, indented, with a trailing newline.
void print_json(const nlohmann::json& j);

}  // namespace rigtwin::app
