// `rigtwin daq export` end to end (issue 18): a run recorded from a replayed log and one from the
// virtual rig are exported with the real binary, the exported logs recorded again with replay:,
// and the two runs compared row for row in the SQLite file: the same ticks and byte-identical
// value BLOBs (NaN included), the same channels and tick resolution. Bad flags exit 2 and leave
// no file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rigtwin/db/sensor_runs.hpp"
#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

using nlohmann::json;

struct StoredRow {
  std::int64_t tick;
  std::vector<unsigned char> values_le;
};

/// The run's rows as stored, in arrival order: what a replay must reproduce exactly.
std::vector<StoredRow> stored_rows(const std::filesystem::path& file, std::int64_t run) {
  db::Connection conn(file.string(), db::OpenMode::read_only);
  auto st = conn.prepare("SELECT tick, values_le FROM sensor_samples WHERE run_id = ? ORDER BY seq");
  st.bind(1, run);
  std::vector<StoredRow> rows;
  while (st.step()) {
    const auto blob = st.column_blob(1);
    rows.push_back({st.column_int64(0), {blob.begin(), blob.end()}});
  }
  return rows;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::int64_t record(const std::filesystem::path& dbfile, const std::string& source) {
  const auto r = run_cli({"daq", "record", "--source", source, "--db", dbfile.string(), "--quiet", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out)["run_id"].get<std::int64_t>() : 0;
}

/// Exports `run`, records the export with replay:, and checks the new run is the old one.
std::filesystem::path export_and_replay(const TempDir& dir, const std::filesystem::path& dbfile, std::int64_t run,
                                        std::int64_t* replayed = nullptr) {
  const auto out = dir.path / ("run-" + std::to_string(run) + ".csv");
  const auto e = run_cli({"daq", "export", "--db", dbfile.string(), "--run", std::to_string(run), "--out", out.string(),
                          "--json"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  const auto again = record(dbfile, "replay:" + out.string());
  if (replayed != nullptr) *replayed = again;
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto a = db::load_sensor_run(conn, run);
  const auto b = db::load_sensor_run(conn, again);
  EXPECT_EQ(a.info.channels, b.info.channels);
  EXPECT_EQ(a.info.tick_resolution_s, b.info.tick_resolution_s);
  const auto ra = stored_rows(dbfile, run), rb = stored_rows(dbfile, again);
  EXPECT_EQ(ra.size(), b.ticks.size());
  EXPECT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < std::min(ra.size(), rb.size()); ++i) {
    if (ra[i].tick != rb[i].tick || ra[i].values_le != rb[i].values_le) {
      ADD_FAILURE() << "row " << i << " differs: tick " << ra[i].tick << " vs " << rb[i].tick;
      break;
    }
  }
  return out;
}

TEST(CliDaqExport, AReplayedLogWithDropoutsAndBadLinesComesBackBitForBit) {
  TempDir dir;
  const auto log = dir.path / "lab.csv";
  // 0.1 ms ticks, three channels out of index order, empty fields, digits beyond a double's
  // precision, and bad lines of each kind.
  std::ofstream(log) << "# rig: bench-rig-1\n# tick_resolution_s: 0.0001\n# sample_rate_hz: 1000\n"
                        "# operator: A. Lab: night shift\n"
                        "time_s,bottom.y_mm,top.z_mm,middle.x_mm\n"
                        "0.000,0.0123,-0.4,0.1\n"
                        "0.001,0.12345678901234567890,,-0.000001\n"
                        "0.002,0.1\n"                       // truncated
                        "0.003,nan,0.2,0.3\n"               // non-finite
                        "0.004,0.1,0.2x,0.3\n"              // not a number
                        "0.005,1e-3,-0,2.5E+1\n"
                        "0.0045,0.1,0.2,0.3\n"              // out of order: a sample on its own
                        "0.006,,,\n"
                        "0.007,-0.33333333333333331,0.7,0.1\n";
  const auto dbfile = dir.path / "rig.db";
  const auto run = record(dbfile, "replay:" + log.string());
  ASSERT_GT(run, 0);
  std::int64_t again = 0;
  const auto out = export_and_replay(dir, dbfile, run, &again);
  const std::string text = read_text(out);
  EXPECT_NE(text.find("# tick_resolution_s: 0.0001\n# sample_rate_hz: 1000\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# operator: A. Lab: night shift\n"), std::string::npos) << text;
  EXPECT_NE(text.find("time_s,bottom.y_mm,top.z_mm,middle.x_mm\n0.0000,0.0123,-0.4,0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n0.0060,,,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n0.0050,0.001,-0,25\n"), std::string::npos) << text;  // -0 kept: its sign bit is stored
  // The bad lines: rejected-on-their-own ones raw (quarantined again, same reasons), the row out
  // of order as a comment (it would be a sample elsewhere).
  EXPECT_NE(text.find("\n0.002,0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# quarantined line 12 ("), std::string::npos) << text;
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto before = db::load_quarantined_lines(conn, run);
  const auto after = db::load_quarantined_lines(conn, again);
  ASSERT_EQ(before.size(), 4u);
  ASSERT_EQ(after.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(after[i].raw, before[i].raw);
    EXPECT_EQ(after[i].reason, before[i].reason);
  }
  const auto data = db::load_sensor_run(conn, again);
  ASSERT_EQ(data.ticks.size(), 5u);
  EXPECT_EQ(data.ticks[1], 10);  // 1 ms in 0.1 ms ticks
  EXPECT_TRUE(std::isnan(data.values_m[1 * 3 + 1]));
  EXPECT_TRUE(std::signbit(data.values_m[2 * 3 + 1]));
  EXPECT_EQ(data.values_m[0], 0.0123e-3);  // the decimal read exactly
}

TEST(CliDaqExport, AVirtualRigRunAtFullPrecisionComesBackBitForBit) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  // No quantisation: every value a full 53-bit double; dropouts give NaN runs.
  const auto run = record(dbfile, "virtual:?table=top,bottom&rate_hz=2000&duration_s=0.5&noise_mm=0.003&"
                                  "resolution_mm=0&dropout_hz=40&h2=0.1&seed=18");
  ASSERT_GT(run, 0);
  {
    db::Connection conn(dbfile.string(), db::OpenMode::read_only);
    const auto data = db::load_sensor_run(conn, run);
    ASSERT_EQ(data.ticks.size(), 1000u);
    std::size_t nan = 0;
    for (double v : data.values_m) nan += std::isnan(v) ? 1 : 0;
    EXPECT_GT(nan, 0u);  // the NaN case is exercised
  }
  const auto out = export_and_replay(dir, dbfile, run);
  const std::string text = read_text(out);
  // The recorder's own keys go back; the time base is always written.
  EXPECT_NE(text.find("# tick_resolution_s: 1e-06\n# sample_rate_hz: 2000\n"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("# axis.x.frequency_hz: "), std::string::npos);
  EXPECT_NE(text.find("\ntime_s,top.x_mm,top.y_mm,top.z_mm,bottom.x_mm,bottom.y_mm,bottom.z_mm\n0.000000,"),
            std::string::npos);
}

TEST(CliDaqExport, BadFlagsExitTwoAndLeaveNoFile) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto run = record(dbfile, "virtual:?table=top&rate_hz=500&duration_s=0.1");
  ASSERT_GT(run, 0);
  const auto out = dir.path / "exists.csv";
  std::ofstream(out) << "keep me\n";
  const std::vector<std::string> base = {"daq", "export", "--db", dbfile.string(), "--run", std::to_string(run)};
  auto r = run_cli(with(base, {"--out", out.string()}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(out), "keep me\n");
  r = run_cli(with(base, {"--out", out.string(), "--force"}));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(out).rfind("# tick_resolution_s: 1e-06\n", 0), 0u);

  const auto fresh = dir.path / "fresh.csv";
  r = run_cli({"daq", "export", "--db", dbfile.string(), "--run", "99", "--out", fresh.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("99"), std::string::npos) << r.err;
  r = run_cli({"daq", "export", "--db", dbfile.string(), "--run", "x1", "--out", fresh.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--run"), std::string::npos) << r.err;
  r = run_cli(with(base, {"--out", (dir.path / "no-such-folder" / "log.csv").string()}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  if (::geteuid() != 0) {  // root writes into a read-only folder anyway
    const auto ro = dir.path / "ro";
    std::filesystem::create_directory(ro);
    std::filesystem::permissions(ro, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    r = run_cli(with(base, {"--out", (ro / "log.csv").string()}));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    std::filesystem::permissions(ro, std::filesystem::perms::owner_all);
  }
  // Only the two files this test made: no temporary, no half-written export.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    const auto n = e.path().filename().string();
    if (n.rfind("rig.db", 0) != 0 && n != "ro") names.push_back(n);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"exists.csv"}));
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    if (e.path().filename() == "ro") {
      EXPECT_TRUE(std::filesystem::is_empty(e.path()));
    }
  }
}

TEST(CliDaqExport, ChannelsOfEveryKindComeBackBitForBitInTheirOwnUnits) {
  // Issue 18's channel kinds: accelerometers beside the displacement sensors, each table's
  // temperature and humidity; each column in its log unit, each value back to the same bits.
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto run = record(dbfile, "virtual:?table=top&accel=1&env=1&rate_hz=2000&duration_s=0.5&resolution_mm=0&"
                                  "dropout_hz=20&seed=23");
  ASSERT_GT(run, 0);
  const auto out = export_and_replay(dir, dbfile, run);
  const std::string text = read_text(out);
  EXPECT_NE(text.find("\ntime_s,top.x_mm,top.y_mm,top.z_mm,top.x.accel_m_s2,top.y.accel_m_s2,top.z.accel_m_s2,"
                      "top.temperature_c,top.humidity_percent\n"),
            std::string::npos)
      << text.substr(0, 600);
  db::Connection conn(dbfile.string(), db::OpenMode::read_only);
  const auto data = db::load_sensor_run(conn, run);
  ASSERT_EQ(data.info.channels.size(), 8u);
  EXPECT_EQ(data.info.channels[3], "top.x.accel");
  EXPECT_EQ(data.info.channels[7], "top.humidity");
  // Stored in SI: humidity as a fraction, temperature in degC, acceleration in m/s^2.
  double hum = 0, temp = 0, acc_max = 0;
  std::size_t n = 0;
  for (std::size_t r = 0; r < data.ticks.size(); ++r) {
    const double* row = &data.values_m[r * 8];
    if (std::isnan(row[6]) || std::isnan(row[7]) || std::isnan(row[3])) continue;
    temp += row[6];
    hum += row[7];
    acc_max = std::max(acc_max, std::abs(row[3]));
    ++n;
  }
  ASSERT_GT(n, 500u);
  EXPECT_NEAR(temp / static_cast<double>(n), 22.0, 0.05);
  EXPECT_NEAR(hum / static_cast<double>(n), 0.45, 0.005);
  // 30 Hz at the inverter is 28.8 Hz at the table (Eq. 2, 2880 r/min at 50 Hz): A w^2 = 16.37 m/s^2 (+ noise).
  EXPECT_NEAR(acc_max, 0.5e-3 * std::pow(2 * 3.14159265358979 * 28.8, 2), 0.3);
}

}  // namespace
}  // namespace rigtwin::test
