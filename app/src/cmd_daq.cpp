// placeholder until the daq command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_daq_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
