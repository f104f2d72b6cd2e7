// placeholder until the motor command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_motor_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
