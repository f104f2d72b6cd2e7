#pragma once
// A stored sensor run written back as a log in the documented format (docs/daq-format.md), the
// inverse of recording a replay (`rigtwin daq export`, issue 18): recording the written file with
// `replay:` stores the same ticks and the same value bits (NaN included), channels and tick
// resolution. Lives in record/ because it is the one place daq (the format) meets db (the run).
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/db/sensor_runs.hpp"

namespace rigtwin::record {

struct RunLogResult {
  std::int64_t rows = 0;                  ///< sample rows written
  std::size_t quarantined_raw = 0;        ///< bad lines written back as they arrived (a replay re-quarantines them)
  std::size_t quarantined_comments = 0;   ///< bad lines that would read as samples on their own, written as comments
  std::vector<std::string> warnings;      ///< metadata that could not be written as it was stored
};

/// The "# key: value" lines of a run: tick_resolution_s first (the run's own, shortest round-trip
/// text), then sample_rate_hz when the metadata has a valid one, then every other key of
/// metadata_json in key order (as stored) (strings as they are, other JSON values as JSON text). Keys
/// a log line cannot hold (empty, with ':' or a line break) are left out with a warning, values
/// with a line break are written as JSON strings with a warning.
[[nodiscard]] daq::LogMetadata run_log_metadata(const db::SensorRunData& inRun, std::vector<std::string>& outWarnings);

/// Writes the metadata, the header of the run's channels in stored order and one row per stored
/// sample (ticks ascending, time from the integer ticks, values in mm that read back to the same
/// bits, NaN as an empty field). The quarantined lines go back between the rows where their own
/// time puts them (a line without a readable time stays after the bad line before it): raw when a
/// parser rejects the line on its own, so a replay quarantines it again with the same reason, and
/// as a comment ("# quarantined line N (reason): raw") when it would read as a sample out of its
/// place (a row out of order, a row before the header, a line cut by a reconnect), so a replay
/// stores no sample the run did not have. Throws rigtwin::InputError("--run", ...) for a channel
/// that has no log column.
RunLogResult write_run_log(std::ostream& out, const db::SensorRunData& inRun,
                           const std::vector<db::QuarantinedLine>& inQuarantined);

}  // namespace rigtwin::record
