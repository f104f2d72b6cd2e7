// The HTML report renderer (issue 5 "Report"): self-contained output, well-formed SVG, a data
// mark per series, escaping, nice ticks, friendly notes for missing parts, no NaN/inf, and an
// example page (shaped like the seed paper's Fig. 7-9) screenshot in headless Chromium if present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <rigtwin/model/kinematics.hpp>
#include <string>
#include <string_view>

#include "rigtwin/report/data.hpp"
#include "rigtwin/report/figures.hpp"
#include "rigtwin/report/html.hpp"
#include "rigtwin/report/svg.hpp"
#include "rigtwin/report/tables.hpp"

namespace rt = rigtwin::report;
namespace svg = rigtwin::report::svg;

namespace {

constexpr double cNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// Every reference that would make a browser or mail client fetch something.
std::vector<std::string> external_references(const std::string& html) {
  const std::string h = lower(html);
  std::vector<std::string> found;
  for (const char* bad :
       {"http:", "https:", "//", "src=", "@import", "url(", "<script", "<link", "<img", "<iframe"})
    if (h.find(bad) != std::string::npos) found.emplace_back(bad);
  for (std::size_t p = h.find("href="); p != std::string::npos; p = h.find("href=", p + 5))
    if (h.compare(p, 7, "href=\"#") != 0) found.push_back(h.substr(p, 30));
  return found;
}

// Whether a whole word (a maximal run of a-z) of the lowercased page is nan, inf or infinity.
// (Scanned by hand, not with std::regex: GCC 12 with -fsanitize=address -O2 warns
// maybe-uninitialized inside <regex>, an error in the asan preset's -Werror build.)
bool has_nan_or_inf(const std::string& html) {
  const std::string h = lower(html);
  auto letter = [](char c) { return c >= 'a' && c <= 'z'; };
  for (std::size_t i = 0; i < h.size();) {
    if (!letter(h[i])) { ++i; continue; }
    std::size_t j = i;
    while (j < h.size() && letter(h[j])) ++j;
    const std::string_view word(h.data() + i, j - i);
    if (word == "nan" || word == "inf" || word == "infinity") return true;
    i = j;
  }
  return false;
}

/// The marks of each <g class="series"> block (series groups hold no nested <g>).
std::vector<std::string> series_blocks(const std::string& html) {
  std::vector<std::string> out;
  for (std::size_t p = html.find("<g class=\"series\""); p != std::string::npos;
       p = html.find("<g class=\"series\"", p + 1)) {
    const std::size_t e = html.find("</g>", p);
    out.push_back(html.substr(p, e == std::string::npos ? std::string::npos : e - p));
  }
  return out;
}

/// Synthetic data shaped like the seed paper's Fig. 7/8: densities 0.45-0.58 over 5-35 Hz, the
/// larger amplitude peaking at a lower frequency; the twin close to the experiment.
rt::ReportData example_data() {
  rt::ReportData d;
  d.title = "316L 30 µm in container C50: vibration sweep";
  d.database_path = "/lab/rig/rigtwin-demo.db";
  d.generated_at = "2026-12-14T06:00:00Z";
  d.code_version = "0.1.0 (example)";
  rt::DensitySweep sweep;
  sweep.name = "316L 30 µm, C50";
  sweep.powder = "316L 30 µm";
  const double amps_m[] = {0.5e-3, 1.0e-3};
  const double peak_hz[] = {24.0, 15.0};
  std::int64_t id = 1;
  for (int a = 0; a < 2; ++a) {
    rt::AmplitudeSeries s;
    s.amplitude_m = amps_m[a];
    for (double f = 5.0; f <= 35.0; f += 5.0) {
      const double shape = std::exp(-std::pow((f - peak_hz[a]) / 9.0, 2));
      const double wobble = 0.006 * std::sin(1.7 * f + a);
      const double rho_exp = 0.45 + 0.125 * shape + wobble;
      const double rho_sim = 0.452 + 0.12 * shape;
      const double u = 0.004 + 0.0002 * f / 5.0;
      s.experiments.push_back({f, rho_exp, u, "experiment " + std::to_string(id)});
      s.simulations.push_back({f, rho_sim, 0.0, "sim " + std::to_string(100 + id)});
      rt::ExperimentReport e;
      e.id = id;
      e.label =
          "A " + svg::format_fixed(amps_m[a] * 1e3, 1) + " mm, " + svg::format_fixed(f, 0) + " Hz";
      e.powder = "316L 30 µm";
      e.container = "C50 (D = 50 mm)";
      for (char axis : {'x', 'y', 'z'}) {
        rt::AxisReport ar;
        ar.axis = axis;
        const double fi = f / (1.0 - 0.035);
        ar.settings = rt::AxisSettings{fi, a == 0 ? 40.0 : 80.0};
        ar.measured = rt::AxisMeasurement{{amps_m[a] * (axis == 'z' ? 1.0 : 0.8), 0.004e-3},
                                          {f + 0.01 * std::sin(f), 0.005},
                                          {axis == 'x'   ? 0.0
                                           : axis == 'y' ? 1.571
                                                         : 0.3,
                                           0.01}};
        ar.motor_model_frequency_hz = fi * (1.0 - 0.035);
        ar.motor_model_slip = 0.035;
        e.axes.push_back(ar);
      }
      e.density_before = rt::Uncertain{0.452 + 0.001 * a, 0.004};
      e.density_after = rt::Uncertain{rho_exp, u};
      e.simulated = rt::SimulatedDensities{rho_sim + 0.011, rho_sim, rho_sim - 0.012, rho_sim,
                                           60.0 + 7.0 * f};
      d.experiments.push_back(e);
      ++id;
    }
    sweep.amplitudes.push_back(s);
  }
  d.sweeps.push_back(sweep);
  // Two traces: 2 kHz for 2 s, sine plus small deterministic noise.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.012e-3);
  for (char axis : {'z', 'x'}) {
    rt::DisplacementTrace t;
    t.label = "Experiment 10, top table";
    t.axis = axis;
    t.fit_amplitude_m = axis == 'z' ? 1.003e-3 : 0.801e-3;
    t.fit_frequency_hz = 15.02;
    t.fit_phase_rad = axis == 'z' ? 0.31 : -1.2;
    t.fit_offset_m = 0.02e-3;
    for (int i = 0; i < 4000; ++i) {
      const double ts = i / 2000.0;
      t.t_s.push_back(ts);
      t.y_m.push_back(t.fit_offset_m +
                      t.fit_amplitude_m * std::sin(2 * std::numbers::pi * t.fit_frequency_hz * ts +
                                                   t.fit_phase_rad) +
                      noise(rng));
    }
    d.traces.push_back(t);
  }
  rt::PsdComparison p;
  p.powder = "316L 30 µm";
  p.model_label = "Gaussian, mean 30 µm, sd 6 µm";
  std::normal_distribution<double> dist(30e-6, 6e-6);
  for (int i = 0; i < 2000; ++i) p.sample_diameters_m.push_back(std::max(5e-6, dist(rng)));
  for (int i = 0; i <= 200; ++i) {
    const double dm = 8e-6 + 44e-6 * i / 200.0;
    p.model_diameter_m.push_back(dm);
    p.model_pdf_per_m.push_back(std::exp(-0.5 * std::pow((dm - 30e-6) / 6e-6, 2)) /
                                (6e-6 * std::sqrt(2 * std::numbers::pi)));
  }
  d.psds.push_back(p);
  // A calibration of the powder and the density map of an optimisation (issue 15).
  rt::CalibrationReport c;
  c.id = 1;
  c.powder = "316L 30 µm";
  c.active = true;
  c.runs = 36;
  c.surrogate_rmse = 0.003;
  c.surrogate_within_2sd = 0.94;
  c.parameters = {{"friction", "1", 0.05, 0.8, 0.36, 0.05, 0.31, 0.41, 0.27, 0.46},
                  {"rolling_friction", "1", 0.0, 0.3, 0.04, 0.02, 0.02, 0.06, 0.01, 0.09}};
  c.experiments = {{1, {0.612, 0.004}, {0.609, 0.006}, 0.42}, {2, {0.633, 0.004}, {0.637, 0.006}, -0.55}};
  d.calibrations.push_back(c);
  rt::DensityMap m;
  m.name = "optimize 316L 30 µm in C50";
  m.a_lo_m = 0.1e-3;
  m.a_hi_m = 0.5e-3;
  m.f_lo_hz = 5.0;
  m.f_hi_hz = 35.0;
  m.cells_a = m.cells_f = 12;
  for (int ia = 0; ia < 12; ++ia) {
    for (int jf = 0; jf < 12; ++jf) {
      const double gamma = rigtwin::model::vibration_intensity(0.1e-3 + (ia + 0.5) / 12 * 0.4e-3, 5.0 + (jf + 0.5) / 12 * 30.0);
      m.mean.push_back(0.58 + 0.06 * std::exp(-std::pow(std::log(gamma / 1.2), 2)));
      m.sd.push_back(0.003);
    }
  }
  m.runs = {{0.3e-3, 20.0, 0.63, 0.004, "run 7"}, {0.2e-3, 30.0, 0.62, 0.004, "run 8"}};
  m.optimum = rt::DensityMap::Mark{0.35e-3, 27.5, 0.64, 0.003, "optimum"};
  d.density_maps.push_back(m);
  return d;
}

/// The build folder (the pages land where the browser test and a person look for them).
std::filesystem::path build_dir() { return std::filesystem::path(RIGTWIN_BUILD_DIR); }

}  // namespace

TEST(ReportSvg, NiceTicksAreOneTwoFiveStepsCoveringTheRange) {
  const std::pair<double, double> ranges[] = {
      {0.0, 1.0},  {0.45, 0.58},       {5.0, 35.0},      {-3.7, 12.2}, {1e-6, 7e-6},
      {0.0, 1e5},  {-0.02, -0.01},     {0.1234, 0.1236}, {2.0, 2.0},   {0.0, 0.0},
      {17.0, 3.0}, {1e20, 1e20 + 1e5}, {-1e300, 1e300}};
  for (const auto& [lo, hi] : ranges) {
    const svg::Ticks t = svg::nice_ticks(lo, hi);
    ASSERT_GE(t.values.size(), 2u) << lo << ".." << hi;
    EXPECT_LE(t.values.size(), 13u) << lo << ".." << hi;
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << "step " << t.step << " for " << lo << ".." << hi;
    EXPECT_LE(t.values.front(), std::min(lo, hi) + 1e-12 * std::abs(lo));
    EXPECT_GE(t.values.back(), std::max(lo, hi) - 1e-12 * std::abs(hi));
    for (std::size_t i = 1; i < t.values.size(); ++i)
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, 1e-9 * t.step);
    // Every tick is a whole multiple of the step, so the labels are round numbers.
    for (double v : t.values) EXPECT_NEAR(v / t.step, std::round(v / t.step), 1e-6);
  }
  EXPECT_DOUBLE_EQ(svg::nice_ticks(5.0, 35.0).step, 5.0);
  EXPECT_DOUBLE_EQ(svg::nice_ticks(0.45, 0.58).step, 0.02);
  EXPECT_EQ(svg::nice_ticks(0.45, 0.58).decimals, 2);
  EXPECT_DOUBLE_EQ(svg::nice_step(0.4), 0.5);
  EXPECT_DOUBLE_EQ(svg::nice_step(1.0), 1.0);
  EXPECT_DOUBLE_EQ(svg::nice_step(7.5), 10.0);
  EXPECT_DOUBLE_EQ(svg::nice_step(0.14), 0.1);
  EXPECT_DOUBLE_EQ(svg::nice_step(0.25), 0.2);
}

TEST(ReportSvg, EscapesMarkupAndQuotes) {
  EXPECT_EQ(svg::escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  EXPECT_EQ(svg::escape(std::string("x\x01y")), "xy");
  EXPECT_EQ(svg::format_fixed(-0.0001, 2), "0.00");
  EXPECT_EQ(svg::format_fixed(cNaN, 2), "n/a");
}

TEST(ReportSvg, ChartSkipsNonFinitePointsAndHasOneMarkPerPoint) {
  svg::Chart c;
  c.x.title = "f (Hz)";
  c.y.title = "ρ (–)";
  svg::Series s;
  s.name = "exp";
  s.points = {{5, 0.5, 0.01, "p1"},
              {cNaN, 0.5, 0, "bad"},
              {10, std::numeric_limits<double>::infinity(), 0, "bad"},
              {15, 0.55, cNaN, "p2"}};
  c.series.push_back(s);
  svg::Series empty;
  empty.name = "nothing";
  empty.points = {{cNaN, cNaN, 0, "x"}};
  c.series.push_back(empty);
  const std::string out = svg::render_chart(c);
  EXPECT_EQ(count(out, "<g class=\"series\""), 1u);  // the all-NaN series is left out, legend too
  EXPECT_EQ(count(out, "nothing"), 0u);
  const auto blocks = series_blocks(out);
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_EQ(count(blocks[0], "<circle"), 2u);
  EXPECT_EQ(count(out, "<title>p"), 2u);
  EXPECT_EQ(count(out, "bad"), 0u);
  EXPECT_FALSE(has_nan_or_inf(out));
  EXPECT_EQ(count(out, "class=\"errbar\""), 1u);  // only the point with a finite error bar
}

TEST(ReportHtml, ExampleHasNoExternalReferencesAndWellFormedPlots) {
  const rt::ReportData d = example_data();
  const std::string html = rt::render_report_html(d);
  EXPECT_EQ(external_references(html), std::vector<std::string>{});
  EXPECT_FALSE(has_nan_or_inf(html));
  // Balanced <svg> and every one has a viewBox.
  const std::size_t opens = count(html, "<svg");
  EXPECT_EQ(opens, count(html, "</svg>"));
  EXPECT_EQ(opens, 7u);  // density-frequency, density-Gamma, two traces, PSD, calibration, density map
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) {
    const std::string tag = html.substr(p, html.find('>', p) - p);
    EXPECT_NE(tag.find("viewBox=\"0 0 "), std::string::npos) << tag;
  }
  // One series group per series: 2 amplitudes x (experiment, twin) in Fig. 7/8 and Fig. 9, the
  // "same Gamma" marker in Fig. 9, (samples, fit) per trace, (bars, model) for the PSD.
  const auto blocks = series_blocks(html);
  EXPECT_EQ(blocks.size(), 4u + 5u + 2u * 2u + 2u);
  for (const std::string& b : blocks)
    EXPECT_TRUE(b.find("<circle") != std::string::npos || b.find("<path") != std::string::npos)
        << b.substr(0, 80);
  // Hover titles: every density point appears in both density figures.
  std::size_t points = 0;
  for (const auto& a : d.sweeps[0].amplitudes)
    points += a.experiments.size() + a.simulations.size();
  EXPECT_GE(count(html, "<title>A = "), 2 * points);
  // Tables: one block per experiment, header and summary content.
  EXPECT_EQ(count(html, "<div class=\"exp\" id=\"exp-"), d.experiments.size());
  EXPECT_NE(html.find("/lab/rig/rigtwin-demo.db"), std::string::npos);
  EXPECT_NE(html.find("0.1.0 (example)"), std::string::npos);
  EXPECT_NE(html.find("Best experiment"), std::string::npos);
  EXPECT_NE(html.find("Γ alone does not fix the density"), std::string::npos);
  EXPECT_EQ(count(html, "Not available"), 0u);
  EXPECT_NE(html.find("@media print"), std::string::npos);
}

TEST(ReportHtml, CallerTextIsEscapedEverywhere) {
  rt::ReportData d = example_data();
  const std::string evil = "<b>&\"x'</b>";
  d.title = evil;
  d.database_path = evil;
  d.sweeps[0].name = evil;
  d.experiments[0].label = evil;
  d.experiments[0].powder = evil;
  d.traces[0].label = evil;
  d.psds[0].model_label = evil;
  d.sweeps[0].amplitudes[0].experiments[0].label = evil;
  const std::string html = rt::render_report_html(d);
  EXPECT_EQ(html.find(evil), std::string::npos);
  EXPECT_EQ(html.find("<b>&\""), std::string::npos);
  EXPECT_GE(count(html, "&lt;b&gt;&amp;&quot;x&#39;&lt;/b&gt;"), 8u);
}

TEST(ReportHtml, EmptyDataRendersNotAvailableNotesAndNoNumbersOfNothing) {
  const std::string html = rt::render_report_html(rt::ReportData{});
  EXPECT_EQ(count(html, "<svg"), 0u);
  // Summary, frequency, Gamma, traces, PSD, calibration, density map, experiments: each says what
  // is missing and how to add it.
  EXPECT_EQ(count(html, "<b>Not available:</b>"), 8u);
  EXPECT_EQ(count(html, "<b>How to add it:</b>"), 8u);
  EXPECT_FALSE(has_nan_or_inf(html));
  EXPECT_EQ(external_references(html), std::vector<std::string>{});
}

TEST(ReportHtml, NonFiniteInputsNeverReachThePage) {
  rt::ReportData d = example_data();
  d.sweeps[0].amplitudes[0].experiments[1].density = cNaN;
  d.sweeps[0].amplitudes[0].experiments[2].density_uncertainty = cNaN;
  d.sweeps[0].amplitudes[1].simulations[0].frequency_hz = std::numeric_limits<double>::infinity();
  d.experiments[0].density_after = rt::Uncertain{cNaN, cNaN};
  d.experiments[1].simulated->bulk = cNaN;
  d.experiments[2].axes[0].measured->amplitude_m.uncertainty = cNaN;
  d.experiments[3].simulated->run_time_s = -std::numeric_limits<double>::infinity();
  d.traces[0].y_m[3] = cNaN;
  d.traces[1].fit_frequency_hz = cNaN;
  d.psds[0].sample_diameters_m[0] = cNaN;
  d.psds[0].model_pdf_per_m[5] = cNaN;
  const std::string html = rt::render_report_html(d);
  EXPECT_FALSE(has_nan_or_inf(html));
  EXPECT_EQ(count(html, "<svg"), count(html, "</svg>"));
}

TEST(ReportHtml, SweepWithoutTwinRunsSaysHowToAddThem) {
  rt::ReportData d = example_data();
  for (auto& a : d.sweeps[0].amplitudes) a.simulations.clear();
  const std::string html = rt::render_report_html(d);
  EXPECT_NE(html.find("no twin runs for"), std::string::npos);
  EXPECT_NE(html.find("rigtwin sweep"), std::string::npos);
  EXPECT_EQ(count(html, "<svg"), 7u);
}

// Issue 14: a twin prediction shows as twin ± u in the tables with the difference in units of
// the combined uncertainty u_c = sqrt(u_twin^2 + u_exp^2), and as a band around the twin line.
TEST(ReportHtml, PredictionsShowWithTheirUncertaintyAndABand) {
  rt::ReportData d = example_data();
  rt::ExperimentReport& e = d.experiments.front();
  e.density_after = rt::Uncertain{0.500, 0.003};
  e.prediction = rt::TwinPredictionReport{7, {0.508, 0.004}, 30.0, "stretched exp.", 3, true, 812};
  for (auto& a : d.sweeps[0].amplitudes) {
    for (auto& p : a.simulations) {
      p.prediction = true;
      p.density_uncertainty = 0.004;
    }
  }
  const std::string html = rt::render_report_html(d);
  EXPECT_NE(html.find("0.508<span class=\"pm\"> ± 0.004"), std::string::npos);
  // (0.508 - 0.500) / sqrt(0.004^2 + 0.003^2) = 0.008 / 0.005 = +1.6.
  EXPECT_NE(html.find("+1.6 u<sub>c</sub>"), std::string::npos);
  ASSERT_TRUE(rt::twin_minus_experiment_in_u(e).has_value());
  EXPECT_NEAR(*rt::twin_minus_experiment_in_u(e), 1.6, 1e-12);
  EXPECT_NE(html.find("class=\"band\""), std::string::npos);
  EXPECT_NE(html.find("twin ± u"), std::string::npos);
  // Not converged: marked, and the note says what the mark means.
  e.prediction->converged = false;
  const std::string marked = rt::render_report_html(d);
  EXPECT_NE(marked.find("not converged: a replica reached its cap"), std::string::npos);
  // Without predictions: no band and no u_c column values.
  rt::ReportData plain = example_data();
  const std::string p = rt::render_report_html(plain);
  EXPECT_EQ(p.find("class=\"band\""), std::string::npos);
  EXPECT_EQ(p.find(" u<sub>c</sub></td>"), std::string::npos);
}

// Fig. 9 / Eq. 17: two piecewise-linear curves in Gamma; by hand, their largest difference in
// the overlapping Gamma range lies at the end of the overlap, Gamma(1 mm, 20 Hz).
TEST(ReportFigures, LargestGammaSpreadMatchesHandInterpolation) {
  rt::DensitySweep s;
  s.amplitudes.push_back({0.5e-3, {{10, 0.50, 0, ""}, {20, 0.55, 0, ""}, {30, 0.52, 0, ""}}, {}});
  s.amplitudes.push_back({1.0e-3, {{10, 0.53, 0, ""}, {20, 0.48, 0, ""}}, {}});
  const auto g = [](double a, double f) { return rigtwin::model::vibration_intensity(a, f); };
  const auto spread = rt::largest_gamma_spread(s);
  ASSERT_TRUE(spread.has_value());
  const double gamma = g(1.0e-3, 20);
  EXPECT_NEAR(spread->gamma, gamma, 1e-12);
  const double rho_small_a =
      0.55 + (0.52 - 0.55) * (gamma - g(0.5e-3, 20)) / (g(0.5e-3, 30) - g(0.5e-3, 20));
  EXPECT_NEAR(spread->density_high, rho_small_a, 1e-12);
  EXPECT_NEAR(spread->density_low, 0.48, 1e-12);
  EXPECT_DOUBLE_EQ(spread->amplitude_low_m, 1.0e-3);
  const auto best = rt::best_experiment(s);
  ASSERT_TRUE(best.has_value());
  EXPECT_DOUBLE_EQ(best->density, 0.55);
  EXPECT_DOUBLE_EQ(best->frequency_hz, 20.0);
  EXPECT_DOUBLE_EQ(best->amplitude_m, 0.5e-3);
  EXPECT_FALSE(rt::best_simulation(s).has_value());
}

TEST(ReportFigures, ExactSineHasZeroResidualAndPsdBinsHoldEverySample) {
  rt::DisplacementTrace t;
  t.axis = 'z';
  t.fit_amplitude_m = 0.5e-3;
  t.fit_frequency_hz = 20;
  t.fit_phase_rad = 0.4;
  for (int i = 0; i < 1000; ++i) {
    t.t_s.push_back(i * 1e-3);
    t.y_m.push_back(0.5e-3 * std::sin(2 * std::numbers::pi * 20 * i * 1e-3 + 0.4));
  }
  const auto f = rt::trace_figure(t);
  ASSERT_TRUE(f.has_value());
  EXPECT_NE(f->caption_html.find("RMS residual 0.0000 mm over 1000 samples"), std::string::npos)
      << f->caption_html;
  EXPECT_NE(f->caption_html.find("first 0.200 s"), std::string::npos)
      << f->caption_html;  // 4 periods at 20 Hz

  rt::PsdComparison p;
  for (int i = 0; i < 100; ++i) p.sample_diameters_m.push_back((20.0 + 0.1 * i) * 1e-6);
  const auto h = rt::psd_figure(p);
  ASSERT_TRUE(h.has_value());
  // Sum the per-bar counts from the hover titles: every sample lands in exactly one bin.
  const std::string& svg = h->svg;
  const std::string key = "µm: ";
  int total = 0;
  for (auto at = svg.find(key); at != std::string::npos; at = svg.find(key, at + 1)) {
    std::size_t end = at + key.size();
    while (end < svg.size() && svg[end] >= '0' && svg[end] <= '9') ++end;
    if (end > at + key.size() && svg.compare(end, 10, " particles") == 0)
      total += std::stoi(svg.substr(at + key.size(), end - at - key.size()));
  }
  EXPECT_EQ(total, 100);
}

// Writes build-<dir>/report-example.html and, where Debian's chromium is installed, renders it
// headless and checks the screenshot is far from blank: measured with this chromium, a blank
// 1200x2400 page gives a 13 kB PNG and the example page 330 kB; the bar is 60 kB.
TEST(ReportHtml, ExamplePageWritesAndRendersInHeadlessChromium) {
  const std::filesystem::path html_path = build_dir() / "report-example.html";
  {
    std::ofstream out(html_path);
    rt::write_report_html(example_data(), out);
    ASSERT_TRUE(out.good());
  }
  ASSERT_GT(std::filesystem::file_size(html_path), 20000u);
  {  // the fresh-database look: every section a "not available" note
    std::ofstream empty(build_dir() / "report-empty.html");
    rt::write_report_html(rt::ReportData{}, empty);
    ASSERT_TRUE(empty.good());
  }
  if (!std::filesystem::exists("/usr/bin/chromium"))
    GTEST_SKIP() << "no /usr/bin/chromium; wrote " << html_path;
  const std::filesystem::path png = build_dir() / "report-example.png";
  const std::filesystem::path profile = build_dir() / "report-chromium-profile";
  std::filesystem::remove(png);
  const std::string cmd =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu "
      "--disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --hide-scrollbars "
      "--user-data-dir=" +
      profile.string() + " --screenshot=" + png.string() + " --window-size=1200,2400 file://" +
      html_path.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(std::filesystem::exists(png));
  EXPECT_GT(std::filesystem::file_size(png), 60000u);
}
