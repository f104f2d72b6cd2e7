#pragma once
// The demo's lab (`rigtwin demo`): the paper's rig with an assumed eccentric calibration, an
// illustrative iron powder and container, and the bundled readings (examples/experiments/
// demo-readings.csv) entered as experiments. Illustrative data, stated as such in the readings
// file; kept apart from cmd_demo.cpp so the command stays a short script over the libraries.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::app::demo {

inline constexpr const char* cRig = "demo-rig";
inline constexpr const char* cPowder = "demo-iron-30um";
inline constexpr const char* cContainer = "demo-30mm";
inline constexpr const char* cReadings = "experiments/demo-readings.csv";
inline constexpr const char* cBundledLog = "logs/virtual-30hz.csv";

/// Demo assumption, not a calibration: the eccentric setting (percent) scales the amplitude,
/// 7.5 um per unit (40 -> 0.30 mm, 70 -> 0.525 mm).
[[nodiscard]] constexpr double amplitude_m(double setting) noexcept { return setting * 0.75e-5; }

/// The folder holding experiments/ and logs/: `given` (only that one), else the first of
/// ./examples, the installed share/rigtwin/examples beside the command, the source tree's.
/// Throws InputError("--examples", ...) naming the folders tried when none holds the readings.
[[nodiscard]] std::filesystem::path find_examples(const std::string& given);

struct Reading {
  std::string label;
  double setting = 0, inverter_hz = 0, duration_s = 0, mass_g = 0;
  std::vector<double> before_mm, after_mm;
};

/// Throws InputError("FILE:LINE", ...) for a malformed row.
[[nodiscard]] std::vector<Reading> load_readings(const std::filesystem::path& file);

/// Rig, powder, container and one experiment per reading, each only if not there yet (found by
/// name, or by the note "demo:LABEL"). Returns label -> experiment id; `added` counts new ones.
[[nodiscard]] std::map<std::string, std::int64_t> enter_experiments(db::Connection& conn,
                                                                    const std::vector<Reading>& readings, int& added);

}  // namespace rigtwin::app::demo
