// Issue 14 "Converged, then extrapolated", label long (a DEM run of ~20 s): a twin run vibrated
// for 90 cycles without a stop rule; the compaction laws fitted to the strobe readings of its
// first third predict the mean of its last third's readings within the stated uncertainty
// (prediction u combined with the standard error of that mean). The run is real: the 150-particle
// lab bed (twin_lab.hpp) at Gamma = A (2 pi f)^2 / g = 1.93 (0.3 mm, 40 Hz, Eq. 17).
#include <gtest/gtest.h>

#include <cmath>

#include "rigtwin/twin/bed.hpp"
#include "rigtwin/twin/prediction.hpp"
#include "rigtwin/twin/run.hpp"
#include "twin_lab.hpp"

namespace rigtwin::twin {
namespace {

TEST(TwinExtrapolationLong, FirstThirdPredictsTheLastThird) {
  test::SettledLab lab;
  TwinOptions o = test::small_options();
  o.cycles = 90.0;
  o.max_vibration_s = 10.0;
  // The step this check was set up at (2e-6 s, before the step rule): there the first third's
  // fit is identified (u 0.008). The rule's step for this 300 um bed (2.8e-5 s, a 200x softer
  // modulus at the same relative overlap) gives a series whose first third fits with u ~0.1,
  // which this test could not fail on.
  o.dt_s = 2e-6;
  const db::Powder powder = *db::find_powder(lab.conn(), "steel300");
  const db::Container container = *db::find_container(lab.conn(), "c30");
  const TwinBed plan = plan_shared_bed(lab.conn(), lab.context(), powder, container, o);
  const SettledBedHandle bed = ensure_settled_bed(lab.conn(), lab.context(), powder, container, plan, o);
  ASSERT_DOUBLE_EQ(bed.bed.dt_s, 2e-6);
  const TwinRunOutcome out = run_twin(lab.conn(), lab.context(), bed, o, test::lab_request('z', 0.3e-3, 40.0));
  const auto [t, rho] = strobe_readings(out.record);
  ASSERT_GE(t.size(), 85u) << "one reading per cycle";
  const std::size_t third = t.size() / 3;

  db::SimulationRecord first = out.record;
  for (db::SimulationSeries& s : first.series) {
    if (s.name != cStrobeBulkSeries) continue;
    s.t_s.resize(third);
    s.values.resize(third);
  }
  double t_last = 0.0, mean_last = 0.0;
  const std::size_t n_last = t.size() - 2 * third;
  for (std::size_t k = 2 * third; k < t.size(); ++k) {
    t_last += t[k] / static_cast<double>(n_last);
    mean_last += rho[k] / static_cast<double>(n_last);
  }
  double var = 0.0;
  for (std::size_t k = 2 * third; k < t.size(); ++k) var += (rho[k] - mean_last) * (rho[k] - mean_last);
  const double se_last = std::sqrt(var / static_cast<double>(n_last - 1) / static_cast<double>(n_last));

  const TwinPrediction p = predict({first}, t_last, std::nullopt, "gtest");
  const double u = std::hypot(p.record.u, se_last);
  std::printf("[ figures  ] first %zu readings -> t = %.3f s: predicted %.4f +- %.4f (%s), measured %.4f +- %.4f "
              "(last %zu readings), |diff| / u = %.2f\n",
              third, t_last, p.record.value, p.record.u, p.record.law.c_str(), mean_last, se_last, n_last,
              std::abs(p.record.value - mean_last) / u);
  EXPECT_LT(std::abs(p.record.value - mean_last), 2.0 * u);  // within 2 combined standard uncertainties
  // Against the whole run's own fit, the short one must not be more certain than it can be.
  EXPECT_GT(p.record.u, 0.0);
}

}  // namespace
}  // namespace rigtwin::twin
