// placeholder until `daq analyze` lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_daq_analyze_subcommand(CLI::App& /*daq*/) {}
}  // namespace rigtwin::app
