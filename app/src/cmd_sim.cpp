// placeholder until the sim command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_sim_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
