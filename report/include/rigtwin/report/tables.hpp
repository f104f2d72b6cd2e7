#pragma once
// HTML tables of the report: an overview of all experiments and one detail block per
// experiment (settings, measured A/f/phi per axis, motor model, Eq. 8 and twin densities).
#include <optional>
#include <string>

#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

/// "<table>..." overview plus one "<div class="exp">" per experiment; empty string if none.
[[nodiscard]] std::string experiment_tables_html(const ReportData& data);

/// The twin minus the Eq. 8 density after vibration, when both are known: the twin's prediction
/// (issue 14) when there is one, else its last run's final bulk density.
[[nodiscard]] std::optional<double> twin_minus_experiment(const ExperimentReport& e);
/// twin_minus_experiment in units of the combined standard uncertainty
/// u_c = sqrt(u_twin^2 + u_exp^2); only for a prediction (a single run has no u).
[[nodiscard]] std::optional<double> twin_minus_experiment_in_u(const ExperimentReport& e);

/// "45.2 s", "3 min 05 s", "1 h 02 min".
[[nodiscard]] std::string format_duration(double seconds);

}  // namespace rigtwin::report
