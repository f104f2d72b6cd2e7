#pragma once
// Writing the page to a file atomically: a temporary beside it, renamed over it once complete,
// so a reader (a browser refreshing) never sees half a page and a full disk leaves the old one.
#include <filesystem>

#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

/// Throws InputError(path, ...) when the file cannot be written (folder missing, disk full).
void write_report_file(const ReportData& inData, const std::filesystem::path& inFile);

}  // namespace rigtwin::report
