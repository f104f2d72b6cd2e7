// rigtwin: digital twin and data acquisition for a three-axis powder-vibration test rig.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "cli_help.hpp"
#include "commands.hpp"
#include "version.hpp"
#include "rigtwin/model/error.hpp"

int main(int argc, char** argv) {
  CLI::App root{"rigtwin — digital twin and DAQ for a three-axis powder-vibration rig\n"
                "(Yang et al., Materials 13, 4716 (2020)). Results on stdout, diagnostics on stderr."};
  // The version and the commit it was built from (the code_version every stored run carries);
  // needs no database.
  root.set_version_flag("--version", "rigtwin " + rigtwin::app::code_version());
  root.require_subcommand(1);
  std::string log_level = "info";
  bool quiet = false;
  root.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  root.add_flag("-q,--quiet", quiet, "only errors on stderr");
  root.parse_complete_callback([&] {
    auto logger = spdlog::stderr_color_mt("rigtwin");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    spdlog::set_level(quiet ? spdlog::level::err : spdlog::level::from_str(log_level));
  });

  rigtwin::app::add_motor_command(root);
  rigtwin::app::add_density_command(root);
  rigtwin::app::add_psd_command(root);
  rigtwin::app::add_experiment_command(root);
  rigtwin::app::add_powder_command(root);
  rigtwin::app::add_container_command(root);
  rigtwin::app::add_daq_command(root);
  rigtwin::app::add_sim_command(root);
  rigtwin::app::add_twin_command(root);
  rigtwin::app::add_sweep_command(root);
  rigtwin::app::add_calibrate_command(root);
  rigtwin::app::add_optimize_command(root);
  rigtwin::app::add_monitor_command(root);
  rigtwin::app::add_report_command(root);
  rigtwin::app::add_export_command(root);
  rigtwin::app::add_demo_command(root);
  rigtwin::app::add_rig_command(root);
  rigtwin::app::add_sensor_command(root);

  rigtwin::app::finish_help(root);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0 (CLI11 prints them); a usage error is one line naming the flag,
    // exit 2, like every other bad input.
    if (e.get_exit_code() == 0) return root.exit(e);
    std::cerr << "rigtwin: error: " << e.what() << " (rigtwin --help)" << '\n';
    return 2;
  } catch (const rigtwin::InputError& e) {
    std::cerr << "rigtwin: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rigtwin: failed: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
