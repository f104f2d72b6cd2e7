#pragma once
// What the `experiment` subcommands share (cmd_experiment.cpp defines them; the import, edit,
// delete and history subcommands live in cmd_experiment_edit.cpp).
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace rigtwin::app {

/// db field name -> the flag it came from ("heights_before_m[3]" -> "--heights-before-mm[3]").
[[nodiscard]] std::string experiment_flag_for(const std::string& field);
/// An experiment id (a whole number >= 1) or InputError(what, ...).
[[nodiscard]] std::int64_t parse_experiment_id(const std::string& text, const char* what);
/// Comma-separated bed heights in mm -> metres, each > 0 (InputError naming flag[i]).
[[nodiscard]] std::vector<double> parse_heights_mm(const std::string& text, const char* flag);
/// `experiment import|edit|delete|history`, added to the `experiment` command.
void add_experiment_edit_subcommands(CLI::App& experiment);

}  // namespace rigtwin::app
