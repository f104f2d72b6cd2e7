// placeholder until the experiment command lands; the owner replaces this file.
#include "commands.hpp"
namespace rigtwin::app {
void add_experiment_command(CLI::App& /*root*/) {}
}  // namespace rigtwin::app
