#pragma once
// Input of `rigtwin daq analyze`: a CSV log (docs/daq-format.md, read with daq::LogLineParser)
// or a sensor run from the project's SQLite file, turned into one time axis and one value
// column per channel. Time is the log's time_s, or ticks x tick_resolution_s of the run, so
// phases refer to t = 0 of the log or run.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rigtwin::app {

struct AnalysisInput {
  std::string source;                    ///< "log FILE" or "run ID in FILE", for messages
  std::vector<double> t_s;               ///< sample times (s)
  std::vector<std::string> channels;     ///< "top.x", ... in column order
  std::vector<std::vector<double>> values_m;  ///< per channel, NaN = missing (m)
  std::size_t bad_lines = 0;             ///< log lines the parser rejected / quarantined in the run
  std::optional<std::int64_t> experiment_id;  ///< of the run, if it has one
};

/// Throws rigtwin::InputError("--log", ...) if the file cannot be read or has no header/samples,
/// or the parser's "file:line" error for a bad header.
[[nodiscard]] AnalysisInput load_analysis_log(const std::string& file);
/// Throws rigtwin::InputError("--db"/"--run", ...) for a missing file or run.
[[nodiscard]] AnalysisInput load_analysis_run(const std::string& db_file, std::int64_t run_id);

/// Column index of each requested channel ("top.x"); all columns if `requested` is empty.
/// Throws InputError("--channels", "...") naming an unknown or absent channel and what exists.
[[nodiscard]] std::vector<std::size_t> select_channels(const AnalysisInput& input,
                                                       const std::vector<std::string>& requested);

}  // namespace rigtwin::app
