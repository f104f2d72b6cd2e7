#pragma once
// Private to db/: the one path from an ExperimentInput to stored rows, shared by add_experiment,
// update_experiment (experiment_audit.cpp) and the sheet import (experiment_import.cpp), so an
// experiment typed, edited or imported is checked and its Eq. 8 densities computed the same way.
#include <cstdint>
#include <vector>

#include "rigtwin/db/experiments.hpp"

namespace rigtwin::db::detail {

struct PreparedExperiment {
  Rig rig;
  Powder powder;
  Container container;
  std::vector<PhaseDensity> phases;  ///< "before", then "after" if measured
};

/// Validates `in` (field names as add_experiment's errors) and computes Eq. 8 for each phase.
/// Reads only; seeds the default rig when `in.rig` names it (inside the caller's transaction).
[[nodiscard]] PreparedExperiment prepare_experiment(Connection& db, const ExperimentInput& in);

/// The experiments row's columns after the rig/powder/container ids, bound from `in`, starting at
/// parameter `first` of `st`: mass, balance, inverter x/y/z, eccentric x/y/z, duration, table,
/// operator, note (12 parameters). The INSERT and the UPDATE list them in this order.
void bind_experiment_values(Statement& st, int first, const ExperimentInput& in);

/// Writes the heights and Eq. 8 rows of `phases` for experiment `id` (replacing any there).
void write_phases(Connection& db, std::int64_t id, const std::vector<PhaseDensity>& phases);

}  // namespace rigtwin::db::detail
