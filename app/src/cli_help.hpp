#pragma once
// What `--help` shows beyond each command's own flags (issue 19): value types instead of CLI11's
// TEXT for the flags that are read as text so their errors can name them (numbers, lists,
// files, ids), and one example per command as its footer. Applied once to the whole command tree
// after every command is added (main.cpp).
#include <map>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace rigtwin::app {

/// One example per command path ("twin run", "demo", ...): what the footer of its --help shows.
[[nodiscard]] const std::map<std::string, std::string>& command_examples();

/// Types and examples on every command under `root`.
void finish_help(CLI::App& root);

}  // namespace rigtwin::app
