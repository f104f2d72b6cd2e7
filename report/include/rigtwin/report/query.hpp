#pragma once
// The report's data from the project's SQLite file: experiments with their settings, measured
// vibration (IEEE 1057 fit of the carrying table), motor model (Eq. 2), Eq. 8 densities and
// linked twin runs; density-vs-frequency sweeps per powder and container (experiments grouped by
// eccentric setting, twin and sweep runs as lines); displacement traces; the PSD sample against
// its model. The only part of report/ that reads a database; the renderers take ReportData.
#include <cstdint>
#include <string>
#include <vector>

#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

struct ReportSelection {
  std::vector<std::int64_t> experiment_ids;  ///< empty: all (or those of the sweep's powder/container)
  std::string series_name;                   ///< a sweep's name: its runs as the lines, its bed's experiments
  std::size_t max_traces = 6;
};

/// What the page says about where its data came from.
struct ReportSource {
  std::string database_path;
  std::string code_version;
};

/// Throws InputError("experiments", ...) for an unknown id, ("series", ...) for an unknown sweep.
[[nodiscard]] ReportData load_report_data(db::Connection& ioDb, const ReportSource& inSource,
                                          const ReportSelection& inSelection);

}  // namespace rigtwin::report
