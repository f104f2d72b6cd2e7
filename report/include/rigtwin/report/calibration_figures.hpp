#pragma once
// The report's calibration section (issue 15): per calibration its parameters' prior against
// posterior (the prior box, the 95 % and 68 % intervals, the mean), the experiments against the
// calibrated twin with both uncertainties, and per `optimize` series a map of the predicted
// density over A x f (the surrogate's mean, its sd on hover) with the runs, the optimum and the
// experiments marked. Inline SVG, no scripts (svg.hpp's rules).
#include <optional>
#include <string>

#include "rigtwin/report/data.hpp"
#include "rigtwin/report/figures.hpp"

namespace rigtwin::report {

/// Prior against posterior, one row per parameter; nullopt without parameters.
[[nodiscard]] std::optional<Figure> calibration_parameters_figure(const CalibrationReport& calibration);
/// The experiments' table: measured ± u, calibrated twin ± u, residual z (HTML, escaped).
[[nodiscard]] std::string calibration_experiments_table(const CalibrationReport& calibration);
/// The density map; nullopt when it has no cells.
[[nodiscard]] std::optional<Figure> density_map_figure(const DensityMap& map);

}  // namespace rigtwin::report
