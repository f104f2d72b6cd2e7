// Throughput of sensor-sample storage into a real SQLite file (issue 4: >= 1e6 samples/s on the
// 2-core machine; a "sample" is one channel value). Also the alternative layout (one row per tick
// with 9 REAL columns) that docs/schema.md compares against the packed BLOB the writer uses.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"

namespace {

struct TempFile {
  std::filesystem::path dir;
  TempFile() {
    char tpl[] = "/tmp/rigtwin-db-bench-XXXXXX";
    dir = ::mkdtemp(tpl);
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  [[nodiscard]] std::string file() const { return (dir / "bench.db").string(); }
};

const std::vector<std::string> cAllChannels = {"top.x",    "top.y",    "top.z",    "middle.x", "middle.y",
                                               "middle.z", "bottom.x", "bottom.y", "bottom.z"};

// SensorRunWriter into a real WAL file: ticks per iteration = range(1), channels = range(0).
void BM_SensorRunWriter(benchmark::State& state) {
  const auto channels = static_cast<std::size_t>(state.range(0));
  const auto ticks = state.range(1);
  TempFile tmp;
  rigtwin::db::Connection db = rigtwin::db::open_database(tmp.file());
  rigtwin::db::SensorRunInfo info;
  info.source_uri = "bench:";
  info.channels.assign(cAllChannels.begin(), cAllChannels.begin() + static_cast<std::ptrdiff_t>(channels));
  if (std::getenv("NOFK")) db.exec("PRAGMA foreign_keys=OFF");
  std::vector<double> v(channels);
  std::int64_t tick = 0;
  for (auto _ : state) {
    rigtwin::db::SensorRunWriter w(db, info);  // default batch 4096 rows / 0.2 s
    for (std::int64_t i = 0; i < ticks; ++i, ++tick) {
      for (std::size_t c = 0; c < channels; ++c) v[c] = 1e-3 * std::sin(1e-3 * static_cast<double>(tick + static_cast<std::int64_t>(c)));
      w.append(tick, v);
    }
    w.finish(rigtwin::db::RunStatus::complete);
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(ticks * state.range(0)), benchmark::Counter::kIsRate);
  state.counters["file_bytes_per_sample"] =
      static_cast<double>(std::filesystem::file_size(tmp.file())) /
      (static_cast<double>(state.iterations()) * static_cast<double>(ticks * state.range(0)));
}
BENCHMARK(BM_SensorRunWriter)->Args({9, 200000})->Args({3, 200000})->Args({1, 200000})->Unit(benchmark::kMillisecond)->UseRealTime();

// The alternative: one rowid row per tick with 9 REAL columns, same batching (4096 rows).
void BM_RealColumns9(benchmark::State& state) {
  const auto ticks = state.range(0);
  TempFile tmp;
  rigtwin::db::Connection db = rigtwin::db::open_database(tmp.file());
  db.exec(
      "CREATE TABLE alt (run_id INTEGER NOT NULL, seq INTEGER NOT NULL, tick INTEGER NOT NULL, c0 REAL, c1 REAL, "
      "c2 REAL, c3 REAL, c4 REAL, c5 REAL, c6 REAL, c7 REAL, c8 REAL, PRIMARY KEY (run_id, seq)) WITHOUT ROWID");
  rigtwin::db::Statement ins = db.prepare("INSERT INTO alt VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  std::int64_t tick = 0;
  std::int64_t run = 0;
  for (auto _ : state) {
    ++run;
    for (std::int64_t i = 0; i < ticks;) {
      rigtwin::db::Transaction tx(db);
      for (int r = 0; r < 4096 && i < ticks; ++r, ++i, ++tick) {
        ins.bind(1, run).bind(2, i).bind(3, tick);
        for (int c = 0; c < 9; ++c) ins.bind(4 + c, 1e-3 * std::sin(1e-3 * static_cast<double>(tick + c)));
        ins.run();
      }
      tx.commit();
    }
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(ticks * 9), benchmark::Counter::kIsRate);
  state.counters["file_bytes_per_sample"] = static_cast<double>(std::filesystem::file_size(tmp.file())) /
                                            (static_cast<double>(state.iterations()) * static_cast<double>(ticks * 9));
}
BENCHMARK(BM_RealColumns9)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reading a run back (what `daq analyze --db` does).
void BM_LoadSensorRun(benchmark::State& state) {
  TempFile tmp;
  rigtwin::db::Connection db = rigtwin::db::open_database(tmp.file());
  rigtwin::db::SensorRunInfo info;
  info.source_uri = "bench:";
  info.channels = cAllChannels;
  std::int64_t run = 0;
  {
    rigtwin::db::SensorRunWriter w(db, info);
    run = w.run_id();
    std::vector<double> v(9, 1e-3);
    for (std::int64_t i = 0; i < state.range(0); ++i) w.append(i, v);
    w.finish(rigtwin::db::RunStatus::complete);
  }
  for (auto _ : state) benchmark::DoNotOptimize(rigtwin::db::load_sensor_run(db, run));
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(state.range(0) * 9), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LoadSensorRun)->Arg(300000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
