// load_report_data (report/query.hpp) on a real SQLite file built through the db API: the small
// lab of tests/twin (steel300 in c30) with a synthetic sensor run, a second experiment, one in
// another container, and hand-made twin and sweep records (db::insert_simulation) whose
// densities are known, so what the report shows can be checked value for value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/report/query.hpp"
#include "twin_lab.hpp"

namespace rigtwin::report {
namespace {

constexpr double cPi = std::numbers::pi;

/// A stored simulation of the lab's powder in its container with the given densities.
db::SimulationRecord simulation(db::SimulationKind kind, std::optional<std::int64_t> experiment,
                                const std::string& series, double amplitude_m, double frequency_hz,
                                double a, double b, double c, double bulk, double wall_s) {
  static int n = 0;
  db::SimulationRecord r;
  r.kind = kind;
  r.experiment_id = experiment;
  r.powder_id = 1;
  r.container_id = 1;
  r.series_name = series;
  r.content_hash = "hash-" + std::to_string(++n);
  r.scene_text = "# hand-made";
  r.code_version = "0.0.0+gtest";
  r.dt_s = 2e-6;
  r.wall_s = wall_s;
  r.motion = {{'z', amplitude_m, frequency_hz, 0.0}};
  r.results = {{"packing_density_a", a, ""}, {"packing_density_b", b, ""}, {"packing_density_c", c, ""},
               {"packing_density_bulk_eq8", bulk, ""}};
  return r;
}

class ReportQuery : public ::testing::Test {
 protected:
  void SetUp() override {
    conn = std::make_unique<db::Connection>(db::open_database((dir.path / "lab.db").string()));
    test::make_lab(*conn);                                                        // 1
    second = test::add_lab_experiment(*conn, db::CarryingTable::top, 0.030, "second");  // 2
    db::Container c50 = test::lab_container();
    c50.name = "c50";
    c50.inner_diameter_m = 50e-3;
    db::add_container(*conn, c50);
    db::ExperimentInput other;
    other.powder = "steel300";
    other.container = "c50";
    other.powder_mass_kg = 0.08;
    other.inverter_frequency_hz = {0.0, 0.0, 25.0};
    other.eccentric_setting = {0.0, 0.0, 30.0};
    other.heights_before_m.assign(10, 10e-3);
    elsewhere = db::add_experiment(*conn, other);  // 3, in c50
    (void)test::write_sine_run(*conn, 1, {{"top.z", 0.3e-3, 20.0, 0.5, 2e-6}});
    // Two twin runs of experiment 1: the report shows the latest.
    (void)db::insert_simulation(*conn, simulation(db::SimulationKind::twin, 1, "", 0.3e-3, 20.0, 0.50, 0.51, 0.52,
                                                  0.53, 4.0));
    latest_twin = db::insert_simulation(*conn, simulation(db::SimulationKind::twin, 1, "", 0.3e-3, 20.0, 0.561,
                                                          0.572, 0.583, 0.594, 7.5));
  }
  ReportData load(const ReportSelection& sel = {}) {
    return load_report_data(*conn, ReportSource{(dir.path / "lab.db").string(), "0.1.0+gabc"}, sel);
  }
  const ExperimentReport* find(const ReportData& d, std::int64_t id) {
    for (const auto& e : d.experiments)
      if (e.id == id) return &e;
    return nullptr;
  }
  /// Expects load(sel) to throw InputError with where() == `where`.
  void expect_input_error(const ReportSelection& sel, const std::string& where, const std::string& fragment) {
    try {
      (void)load(sel);
      ADD_FAILURE() << "no InputError (expected " << where << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }

  test::LabDir dir;
  std::unique_ptr<db::Connection> conn;
  std::int64_t second = 0, elsewhere = 0, latest_twin = 0;
};

// Eq. 8: rho = (m / rho_p) / ((pi D^2 / 4) H), H the mean of the ten heights.
double eq8(double mass_kg, double diameter_m, double mean_height_m) {
  return mass_kg / test::cLabDensity_kg_m3 / (cPi / 4.0 * diameter_m * diameter_m * mean_height_m);
}

TEST_F(ReportQuery, ExperimentsCarryTheirEq8DensitiesAndTheLatestTwinsDensities) {
  const ReportData d = load();
  ASSERT_EQ(d.experiments.size(), 3u);
  const ExperimentReport* e1 = find(d, 1);
  ASSERT_NE(e1, nullptr);
  EXPECT_EQ(e1->powder, "steel300");
  ASSERT_TRUE(e1->density_before && e1->density_after);
  EXPECT_NEAR(e1->density_before->value, eq8(test::cLabMass_kg, test::cLabContainer_m, 10.045e-3), 1e-12);
  EXPECT_NEAR(e1->density_after->value, eq8(test::cLabMass_kg, test::cLabContainer_m, 9.5e-3), 1e-12);
  EXPECT_GT(e1->density_before->uncertainty, 0.0);
  const db::Experiment stored = db::get_experiment(*conn, 1);
  EXPECT_EQ(e1->density_before->value, stored.phases.front().density.packing_density);
  EXPECT_EQ(e1->density_before->uncertainty, stored.phases.front().density.standard_uncertainty);

  ASSERT_TRUE(e1->simulated.has_value());
  EXPECT_EQ(e1->simulated->position_a, std::optional<double>(0.561));
  EXPECT_EQ(e1->simulated->position_b, std::optional<double>(0.572));
  EXPECT_EQ(e1->simulated->position_c, std::optional<double>(0.583));
  EXPECT_EQ(e1->simulated->bulk, std::optional<double>(0.594));
  EXPECT_EQ(e1->simulated->run_time_s, std::optional<double>(7.5));

  // The measured vibration of its carrying table (IEEE 1057 fit of the sensor run).
  const auto z = std::find_if(e1->axes.begin(), e1->axes.end(), [](const AxisReport& a) { return a.axis == 'z'; });
  ASSERT_NE(z, e1->axes.end());
  ASSERT_TRUE(z->measured.has_value());
  EXPECT_NEAR(z->measured->amplitude_m.value, 0.3e-3, 5.0 * z->measured->amplitude_m.uncertainty);
  EXPECT_NEAR(z->measured->frequency_hz.value, 20.0, 5.0 * z->measured->frequency_hz.uncertainty);
  ASSERT_TRUE(z->settings.has_value());
  EXPECT_EQ(z->settings->inverter_frequency_hz, 20.0);
  EXPECT_FALSE(d.traces.empty());

  // No twin of experiment 2 is stored; its own (smaller) mass gives its own Eq. 8 density.
  const ExperimentReport* e2 = find(d, second);
  ASSERT_NE(e2, nullptr);
  EXPECT_FALSE(e2->simulated.has_value());
  EXPECT_NEAR(e2->density_before->value, eq8(0.030, test::cLabContainer_m, 10.045e-3), 1e-12);
  EXPECT_NE(e2->label.find("second"), std::string::npos) << e2->label;
  const ExperimentReport* e3 = find(d, elsewhere);
  ASSERT_NE(e3, nullptr);
  EXPECT_NEAR(e3->density_before->value, eq8(0.08, 50e-3, 10e-3), 1e-12);
  EXPECT_FALSE(e3->density_after.has_value());  // not measured after vibration
}

TEST_F(ReportQuery, SelectionByExperimentIdsKeepsOnlyThoseInTheGivenOrder) {
  ReportSelection sel;
  sel.experiment_ids = {elsewhere, 1};
  const ReportData d = load(sel);
  ASSERT_EQ(d.experiments.size(), 2u);
  EXPECT_EQ(d.experiments[0].id, elsewhere);
  EXPECT_EQ(d.experiments[1].id, 1);
  EXPECT_EQ(find(d, second), nullptr);
}

TEST_F(ReportQuery, UnknownExperimentIdIsAnInputErrorAtExperiments) {
  ReportSelection sel;
  sel.experiment_ids = {1, 99};
  expect_input_error(sel, "experiments", "experiment 99 not found");
}

TEST_F(ReportQuery, UnknownSeriesIsAnInputErrorAtSeries) {
  ReportSelection sel;
  sel.series_name = "no-such-sweep";
  expect_input_error(sel, "series", "'no-such-sweep'");
  // A twin run's series name is not a sweep.
  (void)db::insert_simulation(*conn, simulation(db::SimulationKind::twin, 1, "tw", 0.3e-3, 20.0, 0.5, 0.5, 0.5, 0.5, 1.0));
  sel.series_name = "tw";
  expect_input_error(sel, "series", "'tw'");
}

// A sweep's name selects its runs as the lines and the experiments of its bed (powder and
// container): experiment 3 (in c50) is left out.
TEST_F(ReportQuery, SeriesSelectsTheSweepsRunsAndTheExperimentsOfItsBed) {
  const std::int64_t s1 = db::insert_simulation(
      *conn, simulation(db::SimulationKind::sweep, std::nullopt, "grid", 0.3e-3, 15.0, 0.5, 0.5, 0.5, 0.571, 1.0));
  const std::int64_t s2 = db::insert_simulation(
      *conn, simulation(db::SimulationKind::sweep, std::nullopt, "grid", 0.3e-3, 30.0, 0.5, 0.5, 0.5, 0.582, 1.0));
  (void)db::insert_simulation(
      *conn, simulation(db::SimulationKind::sweep, std::nullopt, "other", 0.3e-3, 45.0, 0.5, 0.5, 0.5, 0.6, 1.0));
  ReportSelection sel;
  sel.series_name = "grid";
  const ReportData d = load(sel);
  EXPECT_NE(d.title.find("grid"), std::string::npos) << d.title;
  ASSERT_EQ(d.experiments.size(), 2u);
  EXPECT_EQ(find(d, elsewhere), nullptr);
  ASSERT_EQ(d.sweeps.size(), 1u);
  std::vector<DensityPoint> lines;
  for (const auto& a : d.sweeps[0].amplitudes)
    lines.insert(lines.end(), a.simulations.begin(), a.simulations.end());
  ASSERT_EQ(lines.size(), 2u);  // the grid's two runs, not the other sweep's, not the twins
  EXPECT_EQ(lines[0].frequency_hz, 15.0);
  EXPECT_EQ(lines[0].density, 0.571);
  EXPECT_EQ(lines[0].label, "sweep run " + std::to_string(s1));
  EXPECT_EQ(lines[1].frequency_hz, 30.0);
  EXPECT_EQ(lines[1].density, 0.582);
  EXPECT_EQ(lines[1].label, "sweep run " + std::to_string(s2));
}

TEST_F(ReportQuery, SourceFieldsReachTheData) {
  const ReportData d = load();
  EXPECT_EQ(d.database_path, (dir.path / "lab.db").string());
  EXPECT_EQ(d.code_version, "0.1.0+gabc");
  ASSERT_GE(d.generated_at.size(), 20u);
  EXPECT_EQ(d.generated_at.back(), 'Z');  // ISO 8601 UTC
  ASSERT_EQ(d.psds.size(), 1u);           // the one powder
  EXPECT_EQ(d.psds[0].powder, "steel300");
}

}  // namespace
}  // namespace rigtwin::report
