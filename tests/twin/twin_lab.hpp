#pragma once
// A small lab for the in-process twin tests, made through the db API only (no binary): a 300 um
// mono 316L powder in a 30 mm container filled 10 mm (phi ~ 0.55; at the paper's 20-radii wall
// limit, Sec. 4.1, the scaled twin holds a few hundred particles and a run takes seconds), one
// experiment with Eq. 8 heights, synthetic sensor runs written with db::SensorRunWriter, and a
// settled bed made once per test process and copied into each test's own folder.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/context.hpp"
#include "rigtwin/twin/run.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::test {

namespace fs = std::filesystem;

/// The DEM core and the twin log every stage at info; the tests keep warnings and errors only.
inline const bool cQuietLogs = [] {
  spdlog::set_level(spdlog::level::warn);
  return true;
}();

/// A fresh temporary directory removed at scope exit.
struct LabDir {
  fs::path path;
  LabDir() {
    char tpl[] = "/tmp/rigtwin-twin-test-XXXXXX";
    const char* made = ::mkdtemp(tpl);
    if (made == nullptr) throw std::runtime_error("mkdtemp failed");
    path = made;
  }
  ~LabDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  LabDir(const LabDir&) = delete;
  LabDir& operator=(const LabDir&) = delete;
};

inline constexpr double cLabDiameter_m = 300e-6;      ///< mono powder
inline constexpr double cLabDensity_kg_m3 = 7980.0;   ///< 316L (model/src/material.cpp)
inline constexpr double cLabContainer_m = 30e-3;      ///< inner diameter
inline constexpr double cLabFill_m = 10e-3;           ///< bed height before vibration (mean)
inline constexpr double cLabMass_kg = 0.031;          ///< phi ~ 0.55 at 10 mm in 30 mm

inline db::Powder lab_powder() {
  db::Powder p;
  p.name = "steel300";
  p.material_key = "316L";
  p.particle_density_kg_m3 = cLabDensity_kg_m3;
  p.psd_kind = db::PsdKind::mono;
  p.psd_diameter_m = cLabDiameter_m;
  return p;
}

inline db::Container lab_container() {
  db::Container c;
  c.name = "c30";
  c.inner_diameter_m = cLabContainer_m;
  c.height_m = 60e-3;
  return c;
}

/// An experiment of steel300 in c30 with ten heights 10.00 .. 10.09 mm before vibration.
inline std::int64_t add_lab_experiment(db::Connection& conn, db::CarryingTable table = db::CarryingTable::top,
                                       double mass_kg = cLabMass_kg, const std::string& note = {}) {
  db::ExperimentInput in;
  in.powder = "steel300";
  in.container = "c30";
  in.powder_mass_kg = mass_kg;
  in.inverter_frequency_hz = {20.0, 0.0, 20.0};
  in.eccentric_setting = {40.0, 0.0, 40.0};
  in.vibration_duration_s = 30.0;
  in.table = table;
  in.note = note;
  for (int i = 0; i < 10; ++i) {
    in.heights_before_m.push_back(cLabFill_m * (1.0 + 0.001 * i));
    in.heights_after_m.push_back(cLabFill_m * 0.95);
  }
  return db::add_experiment(conn, in);
}

/// Rig, powder, container and one experiment (id 1, top table) in a fresh database.
inline void make_lab(db::Connection& conn) {
  db::ensure_default_rig(conn);
  db::add_powder(conn, lab_powder());
  db::add_container(conn, lab_container());
  add_lab_experiment(conn);
}

/// A vibration of the lab's bed on one axis.
inline twin::TwinRunRequest lab_request(char axis, double amplitude_m, double frequency_hz,
                                        db::SimulationKind kind = db::SimulationKind::sweep,
                                        const std::string& series = "lab") {
  twin::TwinRunRequest q;
  q.kind = kind;
  q.powder_id = 1;
  q.container_id = 1;
  q.series_name = series;
  q.axes = {{axis, amplitude_m, frequency_hz, 0.0}};
  return q;
}

/// The twin options that keep a run to seconds (like `--particles 150 --cycles 1`).
/// One cycle, no stop rule, one replica: runs of a second or two (too short to predict from).
inline twin::TwinOptions small_options() {
  twin::TwinOptions o;
  o.target_particles = 150;
  o.cycles = 1.0;
  o.settle_window_cycles = 0.0;
  o.replicas = 1;
  return o;
}

/// Long enough for a prediction: 8 cycles (+2 of ramp), about 9 strobe readings, no stop rule,
/// one replica (the fits need n >= 7: model/compaction_law.hpp).
inline twin::TwinOptions predict_options() {
  twin::TwinOptions o = small_options();
  o.cycles = 8.0;
  return o;
}

inline twin::TwinContext lab_context(const fs::path& dir, const std::string& version = "0.0.0+gtest") {
  return twin::TwinContext{dir, version, 1};
}

inline std::int64_t count_rows(db::Connection& conn, const std::string& sql) {
  db::Statement st = conn.prepare(sql);
  st.step();
  return st.column_int64(0);
}

/// One channel of a synthetic sensor run: y = A [sin(2 pi f t + phi) + h2 sin(2 (2 pi f t + phi)
/// + phi2)] + offset + N(0, noise), t = tick x resolution (the source's clock, tick 0 at t = 0),
/// as the virtual rig's `h2`, `h2_phase_rad` (docs/daq-format.md); NaN (missing) for gap_s from
/// gap_start_s on.
struct SineChannel {
  std::string channel;
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
  double noise_m = 0.0;
  double offset_m = 0.0;
  double harmonic2 = 0.0;
  double harmonic2_phase_rad = 0.0;
  double gap_start_s = 0.0;
  double gap_s = 0.0;
};

struct SineRun {
  std::int64_t first_tick = 0;
  double tick_resolution_s = 1e-6;
  double rate_hz = 2000.0;
  double duration_s = 1.5;
  std::uint32_t seed = 3;
  db::RunStatus status = db::RunStatus::complete;
};

/// Writes the run for experiment `experiment_id` through db::SensorRunWriter; returns its id.
inline std::int64_t write_sine_run(db::Connection& conn, std::int64_t experiment_id,
                                   const std::vector<SineChannel>& channels, const SineRun& run = {}) {
  db::SensorRunInfo info;
  info.source_uri = "virtual:?synthetic";
  info.experiment_id = experiment_id;
  info.tick_resolution_s = run.tick_resolution_s;
  for (const auto& c : channels) info.channels.push_back(c.channel);
  db::SensorRunWriter w(conn, info);
  std::mt19937_64 rng(run.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto ticks_per_sample = static_cast<std::int64_t>(std::llround(1.0 / (run.rate_hz * run.tick_resolution_s)));
  const auto n = static_cast<std::int64_t>(std::llround(run.duration_s * run.rate_hz));
  std::vector<double> row(channels.size());
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t tick = run.first_tick + i * ticks_per_sample;
    const double t = static_cast<double>(tick) * run.tick_resolution_s;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const SineChannel& s = channels[c];
      const double phase = 2.0 * std::numbers::pi * s.frequency_hz * t + s.phase_rad;
      row[c] = s.amplitude_m * (std::sin(phase) + s.harmonic2 * std::sin(2.0 * phase + s.harmonic2_phase_rad)) +
               s.offset_m + s.noise_m * noise(rng);
      if (t >= s.gap_start_s && t < s.gap_start_s + s.gap_s) row[c] = std::numeric_limits<double>::quiet_NaN();
    }
    w.append(tick, row);
  }
  w.finish(run.status);
  return w.run_id();
}

/// A lab folder (lab.db + twin/beds/...) whose shared bed of steel300 in c30 is settled with
/// small_options(): made once per process, then copied for each test that needs one, so only
/// the tests about settling pay for a settle run.
class SettledLab {
 public:
  SettledLab() : mDir(std::make_unique<LabDir>()) {
    const fs::path& tpl = template_dir();
    fs::copy(tpl, mDir->path, fs::copy_options::recursive);
    reopen();
    mBed = settle(*mConn, context());  // found stored: reused, no DEM run
  }
  [[nodiscard]] const fs::path& dir() const { return mDir->path; }
  [[nodiscard]] fs::path db_file() const { return mDir->path / "lab.db"; }
  [[nodiscard]] db::Connection& conn() { return *mConn; }
  [[nodiscard]] twin::TwinContext context() const { return lab_context(mDir->path); }
  [[nodiscard]] const twin::SettledBedHandle& bed() const { return mBed; }
  /// Closes the connection (the file stays); reopen() opens it again.
  void close() { mConn.reset(); }
  void reopen() { mConn = std::make_unique<db::Connection>(db::open_database(db_file().string())); }

  /// Plans and ensures the shared bed of the lab's powder in its container.
  static twin::SettledBedHandle settle(db::Connection& conn, const twin::TwinContext& ctx) {
    const db::Powder p = *db::find_powder(conn, "steel300");
    const db::Container c = *db::find_container(conn, "c30");
    const twin::TwinBed plan = twin::plan_shared_bed(conn, ctx, p, c, small_options());
    return twin::ensure_settled_bed(conn, ctx, p, c, plan, small_options());
  }

 private:
  static const fs::path& template_dir() {
    static const LabDir dir;  // removed at exit
    static const bool made = [] {
      db::Connection conn = db::open_database((dir.path / "lab.db").string());
      make_lab(conn);
      (void)settle(conn, lab_context(dir.path));
      return true;
    }();
    (void)made;
    return dir.path;
  }

  std::unique_ptr<LabDir> mDir;
  std::unique_ptr<db::Connection> mConn;
  twin::SettledBedHandle mBed;
};

}  // namespace rigtwin::test
