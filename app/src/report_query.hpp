#pragma once
// The report's data from the project's SQLite file (issue 5 "Report"): experiments with their
// settings, measured vibration (IEEE 1057 fit of the carrying table), motor model (Eq. 2),
// Eq. 8 densities and linked twin runs; density-vs-frequency sweeps per powder and container
// (experiments grouped by eccentric setting, twin and sweep runs as lines); displacement traces;
// the PSD sample against its model.
#include <cstdint>
#include <string>
#include <vector>

#include "report_data.hpp"

namespace rigtwin::app {

struct ReportSelection {
  std::vector<std::int64_t> experiment_ids;  ///< empty: all (or those of the sweep's powder/container)
  std::string series_name;                   ///< a sweep's name: its runs as the lines, its bed's experiments
  std::size_t max_traces = 6;
};

/// Throws InputError("--experiments", ...) for an unknown id, ("--series", ...) for an unknown sweep.
[[nodiscard]] report::ReportData load_report_data(const std::string& db_file, const ReportSelection& selection);

}  // namespace rigtwin::app

namespace rigtwin::app {
/// Loads the data and writes the page atomically (cmd_report.cpp; also used by `demo`).
void write_report_file(const std::string& db_file, const ReportSelection& selection, const std::string& out_file);
}  // namespace rigtwin::app
