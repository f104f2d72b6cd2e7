// placeholder until the density command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_density_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
