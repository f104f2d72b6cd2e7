// The experiment store: rigs, powders, containers, experiments with their Eq. 8 densities.
#include "rigtwin/db/experiments.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

std::vector<double> heights_mm(std::initializer_list<double> mm) {
  std::vector<double> m;
  for (double v : mm) m.push_back(v * 1e-3);
  return m;
}

struct Store {
  Connection db = open_database(":memory:");
  Store() {
    Powder p;
    p.name = "316L-30um";
    p.material_key = "316L";  // catalogue: 7980 kg/m3
    p.psd_kind = PsdKind::gaussian;
    p.psd_mean_m = 30e-6;
    p.psd_std_m = 6e-6;
    add_powder(db, p);
    Container c;
    c.name = "cyl50";
    c.inner_diameter_m = 50e-3;
    c.height_m = 100e-3;
    c.diameter_tolerance_m = 0.05e-3;
    add_container(db, c);
  }
  ExperimentInput input() const {
    ExperimentInput in;
    in.powder = "316L-30um";
    in.container = "cyl50";
    in.powder_mass_kg = 0.5;
    in.balance_resolution_kg = 1e-5;
    in.inverter_frequency_hz = {30.0, 30.0, 0.0};
    in.eccentric_setting = {2.0, 2.0, 0.0};
    in.vibration_duration_s = 600.0;
    in.table = CarryingTable::middle;
    in.operator_name = "A. Tester";
    in.note = "first, \"quoted\" run";
    in.heights_before_m = heights_mm({52.1, 51.8, 52.4, 52.0, 51.9, 52.3, 52.2, 51.7, 52.0, 52.1});
    in.heights_after_m = heights_mm({46.0, 46.2, 45.9, 46.1, 46.3, 45.8, 46.0, 46.1, 46.2, 45.9});
    return in;
  }
  std::int64_t rows() {
    std::int64_t n = 0;
    for (const char* t : {"experiments", "height_readings", "experiment_densities"}) {
      Statement st = db.prepare(std::string("SELECT count(*) FROM ") + t);
      st.step();
      n += st.column_int64(0);
    }
    return n;
  }
};

}  // namespace

TEST(Rigs, DefaultRigIsSeededOnceWithThePapersProtocol) {
  Connection db = open_database(":memory:");
  const auto id = ensure_default_rig(db);
  EXPECT_EQ(ensure_default_rig(db), id);
  const auto rig = find_rig(db, "yang2020");
  ASSERT_TRUE(rig);
  EXPECT_EQ(rig->protocol_height_count, 10);
  EXPECT_EQ(rig->table_count, 3);
  ASSERT_EQ(rig->motors.size(), 3u);
  EXPECT_EQ(rig->motors[0].axis, 'x');
  EXPECT_EQ(rig->motors[0].rated_speed_rpm, 2880.0);
  EXPECT_EQ(rig->motors[0].rated_frequency_hz, 50.0);
  EXPECT_NE(rig->note.find("ASSUMED"), std::string::npos);
  EXPECT_TRUE(find_rig(db, std::to_string(id)).has_value());  // by id too
  EXPECT_FALSE(find_rig(db, "nope").has_value());
}

TEST(Rigs, CalibrationAndMotorsRoundTrip) {
  Connection db = open_database(":memory:");
  Rig rig;
  rig.name = "bench";
  rig.protocol_height_count = 6;
  rig.motors = {{'z', 1440.0, 50.0, ""}};
  rig.calibration = {{'z', 1.0, 0.2e-3, 5.0}, {'z', 2.0, 0.4e-3, 5.0}};
  add_rig(db, rig);
  const auto back = find_rig(db, "bench");
  ASSERT_TRUE(back);
  ASSERT_EQ(back->calibration.size(), 2u);
  EXPECT_EQ(back->calibration[1].amplitude_m, 0.4e-3);
  EXPECT_THROW(add_rig(db, rig), rigtwin::InputError);  // duplicate name
  rig.name = "bad";
  rig.motors = {{'w', 1440.0, 50.0, ""}};
  EXPECT_THROW(add_rig(db, rig), rigtwin::InputError);
  EXPECT_FALSE(find_rig(db, "bad").has_value());
}

TEST(Powders, TakesParticleDensityFromTheCatalogueAndKeepsMeasuredTables) {
  Store s;
  const auto p = find_powder(s.db, "316L-30um");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->particle_density_kg_m3, 7980.0);  // reference-physics.md / catalogue: 316L
  Powder m;
  m.name = "iron-lab";
  m.material_key = "316L";
  m.particle_density_kg_m3 = 7950.0;
  m.psd_kind = PsdKind::measured;
  m.psd_table_diameter_m = {10e-6, 20e-6, 40e-6};
  m.psd_table_cumulative_percent = {0.0, 50.0, 100.0};
  add_powder(s.db, m);
  const auto back = find_powder(s.db, "iron-lab");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->particle_density_kg_m3, 7950.0);
  EXPECT_EQ(back->psd_table_cumulative_percent, m.psd_table_cumulative_percent);
  EXPECT_EQ(list_powders(s.db).size(), 2u);
  m.name = "bad-table";
  m.psd_table_cumulative_percent = {0.0, 60.0, 50.0};  // decreasing CDF
  EXPECT_THROW(add_powder(s.db, m), rigtwin::InputError);
  m.psd_table_cumulative_percent = {0.0, 50.0, 100.0};
  m.material_key = "unobtainium";
  EXPECT_THROW(add_powder(s.db, m), rigtwin::InputError);
  EXPECT_EQ(list_powders(s.db).size(), 2u);
}

TEST(Containers, RejectNonPositiveSizes) {
  Connection db = open_database(":memory:");
  Container c{0, "c", 0.0, 0.1, 0.0, ""};
  try {
    add_container(db, c);
    FAIL() << "no exception";
  } catch (const rigtwin::InputError& e) {
    EXPECT_EQ(e.where(), "container.inner_diameter_m");
  }
  EXPECT_TRUE(list_containers(db).empty());
}

// Eq. 8 of the seed paper as stored must be exactly what the model computes, and agree with the
// hand formula rho = (m / rho_p) / (pi D^2 / 4 * H).
TEST(Experiments, StoresTheSameEq8DensityAsTheModel) {
  Store s;
  const auto in = s.input();
  const auto id = add_experiment(s.db, in);
  const Experiment e = get_experiment(s.db, id);
  ASSERT_EQ(e.phases.size(), 2u);
  EXPECT_EQ(e.phases[0].phase, "before");
  EXPECT_EQ(e.phases[1].phase, "after");
  EXPECT_EQ(e.rig_name, "yang2020");
  EXPECT_EQ(e.table, CarryingTable::middle);
  EXPECT_EQ(e.note, in.note);
  EXPECT_EQ(e.phases[1].heights_m, in.heights_after_m);

  rigtwin::model::DensityInput d;
  d.powder_mass_kg = 0.5;
  d.particle_density_kg_m3 = 7980.0;
  d.container_diameter_m = 50e-3;
  d.diameter_tolerance_m = 0.05e-3;
  d.balance_resolution_kg = 1e-5;
  d.heights_m = in.heights_after_m;
  const auto ref = rigtwin::model::packing_density(d);
  EXPECT_EQ(e.phases[1].density.packing_density, ref.packing_density);
  EXPECT_EQ(e.phases[1].density.standard_uncertainty, ref.standard_uncertainty);
  EXPECT_EQ(e.phases[1].density.mean_height_m, ref.mean_height_m);

  double h = 0;
  for (double v : in.heights_after_m) h += v;
  h /= 10.0;
  const double hand = (0.5 / 7980.0) / (std::numbers::pi * 0.05 * 0.05 / 4.0 * h);
  EXPECT_NEAR(e.phases[1].density.packing_density, hand, 1e-12);
  EXPECT_GT(e.phases[1].density.packing_density, e.phases[0].density.packing_density);  // vibration packs
  EXPECT_GT(e.phases[1].density.standard_uncertainty, 0.0);
}

TEST(Experiments, AfterHeightsAreOptional) {
  Store s;
  auto in = s.input();
  in.heights_after_m.clear();
  const Experiment e = get_experiment(s.db, add_experiment(s.db, in));
  ASSERT_EQ(e.phases.size(), 1u);
  EXPECT_EQ(list_experiments(s.db).size(), 1u);
}

TEST(Experiments, ProtocolHeightCountIsPerRig) {
  Store s;
  Rig rig;
  rig.name = "five";
  rig.protocol_height_count = 5;
  add_rig(s.db, rig);
  auto in = s.input();
  in.rig = "five";
  in.heights_before_m.resize(5);
  in.heights_after_m.resize(5);
  EXPECT_NO_THROW(add_experiment(s.db, in));
  in.heights_after_m.resize(4);
  EXPECT_THROW(add_experiment(s.db, in), rigtwin::InputError);
}

struct BadCase {
  const char* name;
  const char* where;
  void (*spoil)(ExperimentInput&);
};

class ExperimentsBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ExperimentsBadInput, NamesTheFieldAndWritesNothing) {
  Store s;
  ensure_default_rig(s.db);
  const auto before = s.rows();
  auto in = s.input();
  GetParam().spoil(in);
  try {
    add_experiment(s.db, in);
    FAIL() << "no exception";
  } catch (const rigtwin::InputError& e) {
    EXPECT_EQ(e.where(), GetParam().where) << e.what();
  }
  EXPECT_EQ(s.rows(), before);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ExperimentsBadInput,
    ::testing::Values(
        BadCase{"NegativeMass", "powder_mass_kg", [](ExperimentInput& in) { in.powder_mass_kg = -0.1; }},
        BadCase{"NaNMass", "powder_mass_kg", [](ExperimentInput& in) { in.powder_mass_kg = std::nan(""); }},
        BadCase{"ZeroHeight", "heights_before_m[3]", [](ExperimentInput& in) { in.heights_before_m[3] = 0.0; }},
        BadCase{"NegativeAfterHeight", "heights_after_m[9]", [](ExperimentInput& in) { in.heights_after_m[9] = -1e-3; }},
        BadCase{"TooFewHeights", "heights_before_m", [](ExperimentInput& in) { in.heights_before_m.resize(9); }},
        BadCase{"TooFewAfter", "heights_after_m", [](ExperimentInput& in) { in.heights_after_m.resize(3); }},
        BadCase{"HeightAboveContainer", "heights_after_m[0]", [](ExperimentInput& in) { in.heights_after_m[0] = 0.2; }},
        BadCase{"NoHeights", "heights_before_m", [](ExperimentInput& in) { in.heights_before_m.clear(); }},
        BadCase{"UnknownPowder", "powder", [](ExperimentInput& in) { in.powder = "flour"; }},
        BadCase{"UnknownContainer", "container", [](ExperimentInput& in) { in.container = "99"; }},
        BadCase{"UnknownRig", "rig", [](ExperimentInput& in) { in.rig = "other"; }},
        BadCase{"NegativeInverter", "inverter_frequency_y_hz", [](ExperimentInput& in) { in.inverter_frequency_hz[1] = -5; }},
        BadCase{"NegativeDuration", "vibration_duration_s", [](ExperimentInput& in) { in.vibration_duration_s = -1; }}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Experiments, UnknownIdIsAnInputError) {
  Store s;
  try {
    (void)get_experiment(s.db, 42);
    FAIL() << "no exception";
  } catch (const rigtwin::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("experiment 42 not found"), std::string::npos) << e.what();
  }
}

TEST(Experiments, ExportsOneCsvRowPerPhaseWithQuotedText) {
  Store s;
  add_experiment(s.db, s.input());
  add_experiment(s.db, s.input());
  std::ostringstream out;
  export_experiments_csv(s.db, out);
  const std::string csv = out.str();
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("experiment_id,created_at,rig,powder,container,powder_mass_kg", 0), 0u);
  EXPECT_NE(header.find("packing_density,standard_uncertainty"), std::string::npos);
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 4);
  EXPECT_NE(csv.find("\"first, \"\"quoted\"\" run\""), std::string::npos);
  std::ostringstream one;
  export_experiments_csv(s.db, one, {2});
  const std::string one_csv = one.str();
  EXPECT_EQ(std::count(one_csv.begin(), one_csv.end(), '\n'), 3);
}

TEST(Experiments, PersistInARealFile) {
  DbTempDir dir;
  std::int64_t id = 0;
  {
    Connection db = open_database(dir.file());
    Powder p;
    p.name = "p";
    p.material_key = "316L";
    p.psd_kind = PsdKind::mono;
    p.psd_diameter_m = 30e-6;
    add_powder(db, p);
    add_container(db, Container{0, "c", 0.05, 0.1, 0.0, ""});
    ExperimentInput in;
    in.powder = "p";
    in.container = "c";
    in.powder_mass_kg = 0.4;
    in.heights_before_m = std::vector<double>(10, 0.05);
    id = add_experiment(db, in);
  }
  Connection db = open_database(dir.file(), OpenMode::read_only);
  EXPECT_EQ(get_experiment(db, id).phases.at(0).heights_m.size(), 10u);
}
