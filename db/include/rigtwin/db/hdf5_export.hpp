#pragma once
// The database as one HDF5 file for Python (h5py) and Matlab (h5read) users (issue 18): the
// experiments with their Eq. 8 densities, the sensor runs with a time axis, and the simulations
// with their scene and time series. Every dataset carries its unit in a `unit` attribute
// (SI; "1" for a dimensionless quantity). Layout: docs/hdf5.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

/// Which records to write; std::nullopt: all of that kind.
struct Hdf5Selection {
  std::optional<std::vector<std::int64_t>> experiments, sensor_runs, simulations;
};

struct Hdf5ExportSummary {
  std::size_t experiments = 0, sensor_runs = 0, simulations = 0;
};

/// The format version written as the root attribute `rigtwin_hdf5_version`.
inline constexpr int kHdf5FormatVersion = 1;

/// Writes `file` (created or truncated; the caller writes to a temporary and renames it). Unknown
/// ids throw InputError("experiment" / "--run" / "--simulation", ...) before anything is read
/// further; an HDF5 failure throws InputError(file, ...). Reads in one read transaction, so the
/// file is one consistent view even while a recorder writes.
Hdf5ExportSummary export_hdf5(Connection& db, const std::filesystem::path& file, const Hdf5Selection& selection = {});

}  // namespace rigtwin::db
