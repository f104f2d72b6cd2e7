// The report's calibration section (issue 15): prior against posterior per parameter, the
// experiments against the calibrated twin, and the density map over A x f with the runs, the
// optimum and the experiments marked; notes where nothing is stored; no NaN printed.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "rigtwin/report/calibration_figures.hpp"
#include "rigtwin/report/data.hpp"
#include "rigtwin/report/html.hpp"

namespace rigtwin::report {
namespace {

std::size_t occurrences(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

CalibrationReport sample_calibration() {
  CalibrationReport c;
  c.id = 4;
  c.powder = "iron30";
  c.active = true;
  c.runs = 24;
  c.surrogate_rmse = 0.0031;
  c.surrogate_within_2sd = 0.92;
  c.parameters = {{"friction", "1", 0.05, 0.8, 0.41, 0.06, 0.35, 0.47, 0.30, 0.53},
                  {"surface_energy", "J/m2", 0.0, 1e-3, 2e-4, 1e-4, 1e-4, 3e-4, 2e-5, 4.5e-4}};
  c.experiments = {{3, {0.612, 0.004}, {0.609, 0.006}, 0.42}, {5, {0.631, 0.004}, {0.640, 0.006}, -1.25}};
  return c;
}

DensityMap sample_map() {
  DensityMap m;
  m.name = "optimize iron30 in jar30";
  m.a_lo_m = 0.1e-3;
  m.a_hi_m = 0.5e-3;
  m.f_lo_hz = 5.0;
  m.f_hi_hz = 35.0;
  m.cells_a = m.cells_f = 6;
  for (int i = 0; i < 36; ++i) {
    m.mean.push_back(0.60 + 0.001 * i);
    m.sd.push_back(0.002);
  }
  m.runs = {{0.3e-3, 20.0, 0.62, 0.004, "run 7"}, {0.2e-3, 30.0, 0.61, 0.004, "run 8"}};
  m.experiments = {{0.25e-3, 25.0, 0.63, 0.004, "experiment 3"}};
  m.optimum = DensityMap::Mark{0.45e-3, 33.0, 0.635, 0.003, "optimum"};
  return m;
}

TEST(CalibrationRender, PriorAgainstPosteriorPerParameter) {
  const auto f = calibration_parameters_figure(sample_calibration());
  ASSERT_TRUE(f.has_value());
  EXPECT_NE(f->svg.find(">friction<"), std::string::npos);
  EXPECT_NE(f->svg.find(">surface_energy<"), std::string::npos);
  EXPECT_NE(f->svg.find("posterior mean 0.410"), std::string::npos) << f->svg;
  EXPECT_NE(f->svg.find("posterior mean 0.200 mJ/m²"), std::string::npos) << f->svg;  // J/m2 shown as mJ/m2
  EXPECT_NE(f->svg.find("95 % interval 0.300 to 0.530"), std::string::npos);
  EXPECT_EQ(occurrences(f->svg, "<circle"), 2U);  // one mean per parameter
  EXPECT_NE(f->caption_html.find("92 % within 2 sd"), std::string::npos) << f->caption_html;
  EXPECT_FALSE(calibration_parameters_figure(CalibrationReport{}).has_value());
}

TEST(CalibrationRender, ExperimentsAgainstTheCalibratedTwin) {
  const std::string t = calibration_experiments_table(sample_calibration());
  EXPECT_EQ(occurrences(t, "<tr><td>"), 2U);
  EXPECT_NE(t.find("0.6120 ± 0.0040"), std::string::npos) << t;
  EXPECT_NE(t.find("0.6400 ± 0.0060"), std::string::npos) << t;
  EXPECT_NE(t.find("-1.25"), std::string::npos) << t;
}

TEST(CalibrationRender, DensityMapMarksRunsOptimumAndExperiments) {
  const auto f = density_map_figure(sample_map());
  ASSERT_TRUE(f.has_value());
  EXPECT_GE(occurrences(f->svg, "<rect"), 36U);           // every cell
  EXPECT_EQ(occurrences(f->svg, "<circle"), 2U);          // the runs
  EXPECT_NE(f->svg.find("optimum: A 0.450 mm, f 33.00 Hz, predicted 0.6350 ± 0.0030"), std::string::npos);
  EXPECT_NE(f->svg.find("experiment 3 (measured)"), std::string::npos);
  EXPECT_NE(f->svg.find("Frequency f (Hz)"), std::string::npos);
  EXPECT_EQ(f->svg.find("nan"), std::string::npos);
  DensityMap empty = sample_map();
  empty.mean.pop_back();  // cells and values disagree: nothing drawn
  EXPECT_FALSE(density_map_figure(empty).has_value());
}

TEST(CalibrationRender, ThePageHasTheSectionOrItsNotes) {
  ReportData d;
  std::ostringstream without;
  write_report_html(d, without);
  EXPECT_NE(without.str().find("id=\"calibration\""), std::string::npos);
  EXPECT_NE(without.str().find("no calibration stored"), std::string::npos);
  EXPECT_NE(without.str().find("no density map"), std::string::npos);
  d.calibrations.push_back(sample_calibration());
  d.density_maps.push_back(sample_map());
  std::ostringstream with;
  write_report_html(d, with);
  EXPECT_EQ(with.str().find("no calibration stored"), std::string::npos);
  EXPECT_NE(with.str().find("Calibration 4 of iron30 (active)"), std::string::npos);
  EXPECT_NE(with.str().find("optimize iron30 in jar30"), std::string::npos);
}

}  // namespace
}  // namespace rigtwin::report
