// placeholder until the psd command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_psd_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
