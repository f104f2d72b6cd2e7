#pragma once
// Shared by the reliability tests of `rigtwin daq record` (crash, fault, load, security): a
// generated nine-channel log, the real binary started as a child (optionally with resource
// limits), and the check that a database run is an exact prefix of the log it recorded.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {

/// A log as written to disk and as the parser reads it back (what a recorder must store).
struct GeneratedLog {
  std::filesystem::path file;
  std::vector<std::int64_t> ticks;
  std::vector<double> values_m;  // row-major, 9 per tick
  std::size_t width = 0;
  [[nodiscard]] std::size_t rows() const { return ticks.size(); }
};

/// Writes `duration_s` of the virtual rig, all nine channels at `rate_hz`, to `file` and parses
/// it back with the same LogLineParser the replay source uses (unless `keep_in_memory` is false:
/// then only the file is written, for logs too large to hold).
inline GeneratedLog generate_log(const std::filesystem::path& file, double duration_s, double rate_hz = 5000,
                                 std::uint64_t seed = 7, bool keep_in_memory = true) {
  const auto uri = daq::parse_source_uri("virtual:?rate_hz=" + std::to_string(rate_hz) + "&duration_s=" +
                                         std::to_string(duration_s) + "&seed=" + std::to_string(seed) +
                                         "&noise_mm=0.002&dropout_hz=0.5");
  daq::VirtualRig rig(daq::virtual_rig_config_from_uri(uri));
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    daq::LogWriter w(out, rig.config().channels, rig.config().tick_resolution_s);
    w.write_metadata(rig.metadata());
    w.write_header();
    daq::ReadBatch batch;
    for (bool more = true; more;) {
      batch.samples.clear_rows();
      batch.events.clear();
      more = rig.generate(65536, batch);
      w.write_block(batch.samples);
    }
  }
  GeneratedLog log;
  log.file = file;
  if (!keep_in_memory) return log;
  daq::LogLineParser parser(file.string());
  std::ifstream in(file, std::ios::binary);
  std::string line;
  daq::ReadBatch out;
  while (std::getline(in, line)) parser.feed(line, out);
  parser.finish(out);
  log.ticks = std::move(out.samples.ticks);
  log.values_m = std::move(out.samples.values_m);
  log.width = parser.channels().size();
  return log;
}

/// `rigtwin daq record --source replay:FILE?speed=max --json --quiet` into `dbfile`; the result
/// and the wall time it took.
inline std::pair<CliResult, double> record_replay(const GeneratedLog& log, const std::filesystem::path& dbfile) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = run_cli({"daq", "record", "--source", "replay:" + log.file.string() + "?speed=max", "--db", dbfile.string(),
                    "--json", "--quiet"});
  return {std::move(r), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

inline std::string slurp_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string integrity_of(const std::filesystem::path& file) {
  db::Connection conn(file.string(), db::OpenMode::read_only);
  auto st = conn.prepare("PRAGMA integrity_check");
  return st.step() ? st.column_text(0) : "";
}

inline std::vector<db::SensorRunSummary> runs_of(const std::filesystem::path& file) {
  db::Connection conn(file.string(), db::OpenMode::read_only);
  return db::list_sensor_runs(conn);
}

/// Asserts that run `run_id` holds exactly the first n rows of `log` (same ticks, bit-identical
/// values, in order, nothing missing in between); returns n.
inline std::size_t expect_prefix_of(const std::filesystem::path& dbfile, std::int64_t run_id, const GeneratedLog& log) {
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto data = db::load_sensor_run(conn, run_id);
  EXPECT_LE(data.ticks.size(), log.rows()) << "run " << run_id;
  EXPECT_EQ(data.info.channels.size(), log.width);
  const std::size_t n = std::min(data.ticks.size(), log.rows());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n && bad < 5; ++i) {
    if (data.ticks[i] != log.ticks[i]) {
      ADD_FAILURE() << "run " << run_id << " row " << i << ": tick " << data.ticks[i] << ", log has " << log.ticks[i];
      ++bad;
      continue;
    }
    for (std::size_t c = 0; c < log.width; ++c) {
      const double a = data.values_m[i * log.width + c], b = log.values_m[i * log.width + c];
      if (!(a == b || (a != a && b != b))) {  // bit-for-bit, NaN (missing) matching NaN
        ADD_FAILURE() << "run " << run_id << " row " << i << " channel " << c << ": " << a << " vs " << b;
        ++bad;
      }
    }
  }
  return n;
}

}  // namespace rigtwin::test
