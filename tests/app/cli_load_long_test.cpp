// Load, full size (issue 7; label "long", `ctest --preset stress`): one hour of nine channels at
// 5 kHz — 18 million rows, 162 million values — generated into a temporary folder, replayed at
// maximum speed by `rigtwin daq record`, and compared row by row against the log (streamed: the
// run is too large to hold twice in memory).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "record_test_util.hpp"
#include "rigtwin/db/schema.hpp"

namespace rigtwin::test {
namespace {

TEST(LoadLong, OneHourOfNineChannelsAt5kHzRecordsEverySample) {
  TempDir dir;
  const auto log = generate_log(dir.path / "hour.csv", 3600.0, 5000, 11, false);
  const auto dbfile = dir.path / "rig.db";
  const auto [r, wall_s] = record_replay(log, dbfile);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 18000000);
  EXPECT_EQ(j["values"], 162000000);
  // Stream both: the log through the parser, the run through one SELECT in arrival order.
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  auto st = conn.prepare("SELECT tick, values_le FROM sensor_samples WHERE run_id = ? ORDER BY seq");
  st.bind(1, j["run_id"].get<std::int64_t>());
  daq::LogLineParser parser(log.file.string());
  std::ifstream in(log.file, std::ios::binary);
  std::string line;
  std::uint64_t rows = 0, mismatches = 0;
  daq::ReadBatch batch;
  auto check = [&] {
    for (std::size_t i = 0; i < batch.samples.rows(); ++i, ++rows) {
      if (!st.step()) {
        ++mismatches;
        return;
      }
      const auto blob = st.column_blob(1);
      bool same = st.column_int64(0) == batch.samples.ticks[i] && blob.size() == 9 * sizeof(double);
      for (std::size_t c = 0; same && c < 9; ++c) {
        double v = 0;
        std::memcpy(&v, blob.data() + 8 * c, 8);
        const double w = batch.samples.values_m[i * 9 + c];
        same = v == w || (v != v && w != w);
      }
      if (!same && ++mismatches < 5) ADD_FAILURE() << "row " << rows << " differs";
    }
    batch.samples.clear_rows();
  };
  while (std::getline(in, line)) {
    parser.feed(line, batch);
    if (batch.samples.rows() >= 65536) check();
  }
  check();
  EXPECT_FALSE(st.step()) << "the run holds more rows than the log";
  EXPECT_EQ(rows, 18000000u);
  EXPECT_EQ(mismatches, 0u);
  std::printf("[ figures  ] one hour x 9 ch x 5 kHz: %llu rows (%llu values) recorded in %.1f s and compared\n",
              static_cast<unsigned long long>(rows), static_cast<unsigned long long>(rows * 9), wall_s);
}

}  // namespace
}  // namespace rigtwin::test
