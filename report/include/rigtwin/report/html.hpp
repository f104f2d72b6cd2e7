#pragma once
// The experiment-vs-simulation report (issue 5 "Report"): one self-contained HTML page with
// inline CSS and inline SVG, no scripts and no network references, laid out for screen and
// print (A4, one section per page). Header (database, date, code version), summary cards with
// the best (amplitude, frequency) for experiment and twin, the figures (seed paper Fig. 7/8/9,
// displacement traces, PSD), then a table per experiment.
#include <ostream>
#include <string>

#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

/// Writes the whole page to `out`. Absent parts become a "Not available: how to add it" note.
void write_report_html(const ReportData& data, std::ostream& out);

/// Convenience for tests and callers that want the page as a string.
[[nodiscard]] std::string render_report_html(const ReportData& data);

}  // namespace rigtwin::report
