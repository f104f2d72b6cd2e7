// twin_experiment (twin/experiment.hpp): an experiment's twin on the shared bed, driven with the
// fitted vibration of its carrying table (docs/twin.md "What a twin run does"), with every input
// checked before anything is run or stored.
#include <gtest/gtest.h>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/experiment.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

using test::count_rows;

constexpr const char* cAnyRun = "SELECT count(*) FROM simulations";

TEST(TwinExperiment, DrivesTheTwinWithTheFittedVibrationAndReusesIt) {
  test::SettledLab lab;
  // z at 40 Hz, 0.3 mm; x at noise level only (2 um): the twin moves on z alone.
  (void)test::write_sine_run(lab.conn(), 1, {{"top.x", 0.0, 0.0, 0.0, 2e-6}, {"top.z", 0.3e-3, 40.0, 1.2, 2e-6}});
  const ExperimentTwin t = twin_experiment(lab.conn(), lab.context(), 1, test::predict_options());
  EXPECT_TRUE(t.bed.reused);  // the lab's bed, settled once
  EXPECT_EQ(t.bed.checkpoint_path, lab.bed().checkpoint_path);
  EXPECT_FALSE(t.run.reused);
  EXPECT_EQ(count_rows(lab.conn(), "SELECT count(*) FROM simulations WHERE kind = 'twin' AND experiment_id = 1"), 1);
  const db::SimulationRecord s = db::get_simulation(lab.conn(), t.run.simulation_id, false);
  ASSERT_EQ(s.motion.size(), 1u);
  EXPECT_EQ(s.motion[0].axis, 'z');
  EXPECT_NEAR(s.motion[0].amplitude_m, 0.3e-3, 1e-6);  // the fit, within ~20 of its u (~5e-8 m)
  EXPECT_NEAR(s.motion[0].frequency_hz, 40.0, 1e-3);
  EXPECT_NEAR(s.motion[0].phase_rad, 1.2, 1e-2);
  EXPECT_EQ(s.powder_id, std::optional<std::int64_t>(1));
  EXPECT_EQ(s.container_id, std::optional<std::int64_t>(1));

  const ExperimentTwin again = twin_experiment(lab.conn(), lab.context(), 1, test::predict_options());
  EXPECT_TRUE(again.run.reused);
  EXPECT_EQ(again.run.simulation_id, t.run.simulation_id);
  EXPECT_EQ(count_rows(lab.conn(), "SELECT count(*) FROM simulations WHERE kind = 'twin'"), 1);
}

TEST(TwinExperiment, MissingInputsAreRefusedBeforeAnythingIsStored) {
  test::LabDir dir;
  db::Connection conn = db::open_database((dir.path / "lab.db").string());
  test::make_lab(conn);
  const TwinContext ctx = test::lab_context(dir.path);
  for (const auto& [id, fragment] : {std::pair<std::int64_t, std::string>{99, "experiment 99 not found"},
                                     std::pair<std::int64_t, std::string>{1, "has no complete sensor run"}}) {
    try {
      (void)twin_experiment(conn, ctx, id, test::predict_options());
      ADD_FAILURE() << "no TwinError for experiment " << id;
    } catch (const TwinError& e) {
      EXPECT_EQ(e.subject(), Subject::experiment);
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.message();
    }
  }
  EXPECT_EQ(count_rows(conn, cAnyRun), 0);  // not even the settle run
  EXPECT_EQ(count_rows(conn, "SELECT count(*) FROM settled_beds"), 0);
}

}  // namespace
}  // namespace rigtwin::twin
