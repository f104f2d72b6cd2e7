#pragma once
// The report's calibration section from the database (issue 15): every stored calibration with
// its prior, posterior and fitted experiments, and per `optimize` series a density map — the
// surrogate (twin/gaussian_process.hpp) refitted on that series' predictions, on a grid over the
// box its runs span, with its optimum and the experiments of that powder in that container.
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

/// The series-name prefix `rigtwin optimize` gives its runs ("optimize POWDER in CONTAINER").
inline constexpr const char* cOptimizeSeriesPrefix = "optimize ";
/// Cells per side of a density map.
inline constexpr int cDensityMapCells = 24;

/// Appends data.calibrations and data.density_maps; uses data.experiments for the marks.
void load_calibration_data(db::Connection& ioDb, ReportData& ioData);

}  // namespace rigtwin::report
