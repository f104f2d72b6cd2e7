// placeholder until the demo command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_demo_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
