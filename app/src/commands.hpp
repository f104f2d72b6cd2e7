#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the root CLI::App.
// Handlers print results on stdout (text, or JSON with --json) and diagnostics through spdlog on
// stderr; bad input throws rigtwin::InputError, which main() turns into one line and exit code 2.
#include <CLI/CLI.hpp>

namespace rigtwin::app {

void add_motor_command(CLI::App& root);       // cmd_motor.cpp      (Eq. 2)
void add_density_command(CLI::App& root);     // cmd_density.cpp    (Eq. 8)
void add_psd_command(CLI::App& root);         // cmd_psd.cpp        (Eq. 3-7)
void add_experiment_command(CLI::App& root);  // cmd_experiment.cpp (db/)
void add_powder_command(CLI::App& root);      // cmd_powder.cpp     (db/)
void add_container_command(CLI::App& root);   // cmd_container.cpp  (db/)
void add_daq_command(CLI::App& root);         // cmd_daq.cpp        (daq/ -> db/)
void add_daq_analyze_subcommand(CLI::App& daq);  // cmd_daq_analyze.cpp, called by add_daq_command
void add_daq_export_subcommand(CLI::App& daq);   // cmd_daq_export.cpp, called by add_daq_command
void add_sim_command(CLI::App& root);         // cmd_sim.cpp        (sim/)
void add_twin_command(CLI::App& root);        // cmd_twin.cpp       (db -> sim -> db)
void add_sweep_command(CLI::App& root);       // cmd_sweep.cpp      (parameter grids)
void add_calibrate_command(CLI::App& root);   // cmd_calibrate.cpp  (contact parameters, issue 15)
void add_optimize_command(CLI::App& root);    // cmd_optimize.cpp   (best vibration, issue 15)
void add_monitor_command(CLI::App& root);     // cmd_monitor.cpp    (live page, issue 17)
void add_report_command(CLI::App& root);      // cmd_report.cpp     (HTML report)
void add_export_command(CLI::App& root);      // cmd_export.cpp     (CSV, VTK)
void add_demo_command(CLI::App& root);        // cmd_demo.cpp       (the main job)
void add_rig_command(CLI::App& root);         // cmd_rig.cpp        (rigs, motors, eccentric calibrations)
void add_sensor_command(CLI::App& root);      // cmd_sensor.cpp     (sensor records)

}  // namespace rigtwin::app
