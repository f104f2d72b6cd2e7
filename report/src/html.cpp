// The report page (see report_html.hpp): CSS, header, summary cards, figure sections and the
// experiment tables. Every piece of caller text goes through svg::escape; the page holds no
// scripts, no links other than '#' anchors and no url(...), so it can be mailed or printed.
#include "rigtwin/report/html.hpp"

#include <cmath>
#include <sstream>

#include "rigtwin/report/calibration_figures.hpp"
#include "rigtwin/report/figures.hpp"
#include "rigtwin/report/svg.hpp"
#include "rigtwin/report/tables.hpp"

namespace rigtwin::report {
namespace {

using svg::escape;
using svg::format_fixed;

constexpr const char* cCss = R"CSS(
:root { --ink: #1d2330; --muted: #5b6472; --line: #e3e6ea; --accent: #0072B2; --bg: #f4f5f7; }
* { box-sizing: border-box; }
html { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
body { margin: 0; background: var(--bg); color: var(--ink);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", "Noto Sans",
    "Liberation Sans", Arial, sans-serif; }
main { max-width: 1040px; margin: 0 auto; padding: 32px 28px 40px; }
header.top { border-bottom: 3px solid var(--accent); padding: 0 0 16px; margin: 0 0 18px; }
.kicker { text-transform: uppercase; letter-spacing: .12em; font-size: 12px; color: var(--accent);
  font-weight: 700; margin: 0 0 4px; }
h1 { font-size: 30px; line-height: 1.15; margin: 0 0 10px; letter-spacing: -.01em; }
.meta { display: flex; flex-wrap: wrap; gap: 4px 28px; color: var(--muted); font-size: 13.5px; margin: 0; }
.meta b { color: var(--ink); font-weight: 600; }
nav.toc { display: flex; flex-wrap: wrap; gap: 6px 18px; font-size: 13.5px; margin: 0 0 20px; }
a { color: var(--accent); text-decoration: none; }
a:hover { text-decoration: underline; }
section { background: #fff; border: 1px solid var(--line); border-radius: 10px; padding: 22px 26px;
  margin: 0 0 22px; }
h2 { font-size: 20px; margin: 0 0 4px; letter-spacing: -.005em; }
h3 { font-size: 16px; margin: 0 0 4px; }
h3.sub { margin-top: 8px; color: var(--muted); font-size: 13px; text-transform: uppercase; letter-spacing: .06em; }
.lead { color: var(--muted); margin: 0 0 14px; font-size: 14px; max-width: 62em; }
figure { margin: 14px 0 24px; }
figure svg { width: 100%; height: auto; display: block; }
svg.chart text { font-family: inherit; }
figcaption { font-size: 13.5px; color: var(--muted); margin-top: 6px; max-width: 62em; }
figcaption b { color: var(--ink); }
.finding { display: block; color: var(--ink); margin-top: 8px; padding: 7px 12px;
  border-left: 3px solid #D55E00; background: #fdf3ec; border-radius: 0 6px 6px 0; }
.cards { display: grid; grid-template-columns: repeat(auto-fit, minmax(200px, 1fr)); gap: 14px; }
.card { border: 1px solid var(--line); border-radius: 8px; padding: 14px 16px; background: #fff; }
.card.exp-card { border-top: 4px solid #0072B2; }
.card.twin-card { border-top: 4px solid #D55E00; }
.card.plain { border-top: 4px solid #8a929e; }
.card .k { font-size: 11.5px; text-transform: uppercase; letter-spacing: .07em; color: var(--muted); font-weight: 600; }
.card .k span { text-transform: none; letter-spacing: 0; font-weight: 500; }
.card .v { white-space: nowrap; font-size: 23px; font-weight: 650; font-variant-numeric: tabular-nums; margin: 2px 0; }
.card .v small { font-size: 15px; font-weight: 500; color: var(--muted); }
.card .s { font-size: 13.5px; color: var(--ink); }
.card .s span { color: var(--muted); }
.note { border: 1px dashed #b7bfca; background: #fafbfc; border-radius: 8px; padding: 12px 16px;
  color: var(--muted); font-size: 14px; margin: 10px 0; }
.note b { color: var(--ink); }
code { font-family: ui-monospace, "SF Mono", Menlo, Consolas, "Liberation Mono", monospace;
  font-size: .9em; background: #eef0f3; padding: 1px 5px; border-radius: 4px; color: var(--ink);
  white-space: nowrap; }
table { border-collapse: collapse; width: 100%; font-size: 13.5px; font-variant-numeric: tabular-nums;
  margin: 8px 0 6px; }
th, td { padding: 6px 10px; text-align: right; border-bottom: 1px solid var(--line); white-space: nowrap; }
th:first-child, td:first-child, th.t, td.t { text-align: left; }
thead th { font-weight: 600; color: var(--muted); font-size: 12.5px; border-bottom: 2px solid #cfd5dd;
  white-space: normal; vertical-align: bottom; line-height: 1.3; }
tbody tr:nth-child(even) td { background: #fafbfc; }
td.na { color: #a3aab5; }
.pm { color: var(--muted); }
.muted { color: var(--muted); }
.small { font-size: 13px; }
.exp { margin: 22px 0 8px; padding-top: 14px; border-top: 1px solid var(--line); break-inside: avoid; }
.exp-meta { display: flex; gap: 24px; margin: 0 0 4px; color: var(--muted); font-size: 13.5px; }
.exp-meta b { color: var(--ink); font-weight: 600; }
footer { color: var(--muted); font-size: 12.5px; text-align: center; margin: 26px 0 0; }
@media print {
  @page { size: A4; margin: 14mm 12mm; }
  body { background: #fff; font-size: 10.5pt; }
  main { max-width: none; padding: 0; }
  nav.toc { display: none; }
  section { border: none; border-radius: 0; padding: 0; margin: 0; break-before: page; }
  section.summary { break-before: auto; }
  figure, table, .card, .note, .exp { break-inside: avoid; }
  h2, h3 { break-after: avoid; }
  a { color: inherit; text-decoration: none; }
}
)CSS";

std::string note(const std::string& what_html, const std::string& how_html) {
  return "<div class=\"note\"><b>Not available:</b> " + what_html + "<br><b>How to add it:</b> " +
         how_html + "</div>\n";
}

void figure(std::ostringstream& o, const Figure& f) {
  o << "<figure>\n" << f.svg << "<figcaption>" << f.caption_html << "</figcaption></figure>\n";
}

std::size_t count_points(const ReportData& d, bool experiments) {
  std::size_t n = 0;
  for (const DensitySweep& s : d.sweeps)
    for (const AmplitudeSeries& a : s.amplitudes)
      n += experiments ? a.experiments.size() : a.simulations.size();
  return n;
}

std::string best_card(const std::optional<BestPoint>& b, const std::string& kind,
                      const std::string& sweep, const char* css) {
  std::ostringstream o;
  o << "<div class=\"card " << css << "\"><div class=\"k\">Best " << kind
    << (sweep.empty() ? "" : " · <span>" + escape(sweep) + "</span>") << "</div>";
  if (!b) {
    o << "<div class=\"v\"><small>none yet</small></div><div class=\"s\"><span>no " << kind
      << " points in this sweep</span></div></div>";
    return o.str();
  }
  std::string u;
  if (std::isfinite(b->density_uncertainty) && b->density_uncertainty > 0.0)
    u = " <small>± " + format_fixed(b->density_uncertainty, 3) + "</small>";
  o << "<div class=\"v\">ρ = " << format_fixed(b->density, 3) << u
    << "</div><div class=\"s\">A = " << format_mm(b->amplitude_m)
    << ", f = " << format_fixed(b->frequency_hz, 1) << " Hz"
    << (b->label.empty() ? "" : " <span>(" + escape(b->label) + ")</span>") << "</div></div>";
  return o.str();
}

void summary_section(std::ostringstream& o, const ReportData& d) {
  o << "<section class=\"summary\" id=\"summary\"><h2>Summary</h2>"
       "<p class=\"lead\">The densest packing found so far, by experiment (Eq. 8 on the measured "
       "bed) and by "
       "the digital twin (DEM run at the measured vibration).</p><div class=\"cards\">";
  for (const DensitySweep& s : d.sweeps) {
    const std::string name = d.sweeps.size() > 1 ? s.name : std::string();
    o << best_card(best_experiment(s), "experiment", name, "exp-card")
      << best_card(best_simulation(s), "twin", name, "twin-card");
  }
  // Agreement over the experiments that have both an Eq. 8 reading and a twin run.
  double sum_abs = 0.0;
  std::size_t pairs = 0;
  for (const ExperimentReport& e : d.experiments)
    if (const auto diff = twin_minus_experiment(e)) {
      sum_abs += std::abs(*diff);
      ++pairs;
    }
  o << "<div class=\"card plain\"><div class=\"k\">Twin vs experiment</div>";
  if (pairs > 0) {
    o << "<div class=\"v\">" << format_fixed(sum_abs / static_cast<double>(pairs), 3)
      << " <small>mean |Δρ|</small></div><div class=\"s\"><span>over " << pairs << " experiment"
      << (pairs == 1 ? "" : "s") << " with a twin run</span></div>";
  } else {
    o << "<div class=\"v\"><small>no pairs yet</small></div><div class=\"s\"><span>needs an Eq. 8 "
         "reading and a "
         "twin run of the same experiment</span></div>";
  }
  o << "</div><div class=\"card plain\"><div class=\"k\">In this report</div><div class=\"v\">"
    << d.experiments.size() << " <small>experiment" << (d.experiments.size() == 1 ? "" : "s")
    << "</small></div><div class=\"s\"><span>" << count_points(d, true) << " measured and "
    << count_points(d, false) << " twin density points, " << d.traces.size() << " trace"
    << (d.traces.size() == 1 ? "" : "s") << ", " << d.psds.size() << " PSD"
    << (d.psds.size() == 1 ? "" : "s") << "</span></div></div>";
  o << "</div>";
  if (d.sweeps.empty())
    o << note("no density sweep yet, so no best setting.",
              "record experiments at several settings with their Eq. 8 readings "
              "(<code>rigtwin experiment</code>, <code>rigtwin density</code>), or run the twin "
              "over a grid with "
              "<code>rigtwin sweep --db FILE --powder P --container C --amplitudes-mm … "
              "--frequencies-hz …</code>.");
  o << "</section>\n";
}

bool sweep_has_twin(const DensitySweep& s) {
  for (const AmplitudeSeries& a : s.amplitudes)
    if (!a.simulations.empty()) return true;
  return false;
}

void sweep_sections(std::ostringstream& o, const ReportData& d) {
  o << "<section id=\"frequency\"><h2>Packing density against frequency</h2><p class=\"lead\">One "
       "curve per "
       "amplitude, as in the paper's Fig. 7 (300 µm) and Fig. 8 (30 µm): the density first rises "
       "with frequency, "
       "peaks, then falls; larger amplitudes peak at lower frequencies.</p>\n";
  const std::string how_sweep =
      "record experiments with their Eq. 8 readings, or run <code>rigtwin sweep --db FILE --powder "
      "P --container C "
      "--amplitudes-mm … --frequencies-hz …</code>, then render the report again.";
  bool any = false;
  for (const DensitySweep& s : d.sweeps) {
    if (const auto f = density_frequency_figure(s)) {
      figure(o, *f);
      any = true;
      if (!sweep_has_twin(s))
        o << note("no twin runs for " + escape(s.name) + " yet, so no simulation lines.",
                  "<code>rigtwin twin run --db FILE --experiment ID</code> per experiment, or "
                  "<code>rigtwin sweep "
                  "…</code> over the grid.");
    }
  }
  if (!any) o << note("no packing-density points to plot.", how_sweep);
  o << "</section>\n<section id=\"intensity\"><h2>Packing density against vibration intensity "
       "Γ</h2>"
       "<p class=\"lead\">Γ = A(2πf)²/g (Eq. 17) folds amplitude and frequency into one number. "
       "The paper's Fig. 9 "
       "shows it is not enough: the same Γ reached with different amplitudes gives different "
       "densities, so "
       "amplitude and frequency must be chosen separately.</p>\n";
  any = false;
  for (const DensitySweep& s : d.sweeps)
    if (const auto f = density_gamma_figure(s)) {
      figure(o, *f);
      any = true;
    }
  if (!any) o << note("no packing-density points to plot against Γ.", how_sweep);
  o << "</section>\n";
}

void trace_section(std::ostringstream& o, const ReportData& d) {
  o << "<section id=\"traces\"><h2>Measured vibration</h2><p class=\"lead\">Displacement of the "
       "table carrying "
       "the container, with the sine S = A sin(2πft + φ) + offset (Eq. 1) fitted to it; the fitted "
       "A, f and φ are "
       "what the twin is driven with.</p>\n";
  bool any = false;
  for (const DisplacementTrace& t : d.traces)
    if (const auto f = trace_figure(t)) {
      figure(o, *f);
      any = true;
    }
  if (!any)
    o << note("no displacement traces in this database.",
              "record or replay a sensor run with <code>rigtwin daq</code>, link it to the "
              "experiment, and analyse "
              "it (<code>rigtwin daq analyze</code>) so its sine fit is stored.");
  o << "</section>\n";
}

void psd_section(std::ostringstream& o, const ReportData& d) {
  o << "<section id=\"psd\"><h2>Particle size distribution</h2><p class=\"lead\">Diameters drawn "
       "for the twin's "
       "bed against the powder's model distribution (the paper uses Gaussian size "
       "distributions).</p>\n";
  bool any = false;
  for (const PsdComparison& p : d.psds)
    if (const auto f = psd_figure(p)) {
      figure(o, *f);
      any = true;
    }
  if (!any)
    o << note("no particle-size sample to compare with its model.",
              "give the powder a PSD (<code>rigtwin psd …</code>) and run the twin once; the "
              "sampled diameters of "
              "its bed are stored with the run.");
  o << "</section>\n";
}

void calibration_section(std::ostringstream& o, const ReportData& d) {
  o << "<section id=\"calibration\"><h2>Calibration and the densest vibration</h2><p class=\"lead\">The "
       "twin's contact parameters fitted to the experiments (<code>rigtwin calibrate</code>: Bayesian, on a "
       "surrogate of the twin; docs/calibration.md), each experiment against the calibrated twin, and the "
       "twin's predicted density over amplitude and frequency with the optimum <code>rigtwin optimize</code> "
       "found.</p>\n";
  if (d.calibrations.empty()) {
    o << note("no calibration stored.",
              "<code>rigtwin calibrate --db FILE --experiments 3,5,8 --params friction,rolling_friction "
              "--budget 40</code>.");
  }
  for (const CalibrationReport& c : d.calibrations) {
    if (const auto f = calibration_parameters_figure(c)) figure(o, *f);
    o << calibration_experiments_table(c);
  }
  if (d.density_maps.empty()) {
    o << note("no density map: no optimisation stored.",
              "<code>rigtwin optimize --db FILE --powder P --container C --amplitudes-mm 0.1:0.5 --frequencies-hz "
              "5:35 --budget 17</code>.");
  }
  for (const DensityMap& m : d.density_maps) {
    if (const auto f = density_map_figure(m)) figure(o, *f);
  }
  o << "</section>\n";
}

void experiments_section(std::ostringstream& o, const ReportData& d) {
  o << "<section id=\"experiments\"><h2>Experiments</h2><p class=\"lead\">Settings and measured "
       "vibration per "
       "axis, the motor model's frequency and slip, the Eq. 8 packing density before and after "
       "vibration "
       "(± standard uncertainty) and the twin's densities at positions A, B, C and in bulk.</p>\n";
  const std::string tables = experiment_tables_html(d);
  if (tables.empty()) {
    o << note("no experiments in this database.",
              "log one with <code>rigtwin experiment</code> (powder, container, mass, heights, "
              "inverter and eccentric "
              "settings) and attach its sensor run.");
  } else {
    o << tables;
  }
  o << "</section>\n";
}

}  // namespace

void write_report_html(const ReportData& d, std::ostream& out) {
  std::ostringstream o;
  const std::string title = d.title.empty() ? std::string("rigtwin report") : d.title;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
    << escape(title) << "</title>\n<style>" << cCss << "</style>\n</head>\n<body>\n<main>\n";
  o << "<header class=\"top\"><p class=\"kicker\">Experiment vs digital twin · powder packing "
       "under vibration</p>"
    << "<h1>" << escape(title) << "</h1><p class=\"meta\"><span>Database <b>"
    << (d.database_path.empty() ? "—" : escape(d.database_path)) << "</b></span><span>Generated <b>"
    << (d.generated_at.empty() ? "—" : escape(d.generated_at)) << "</b></span><span>rigtwin <b>"
    << (d.code_version.empty() ? "—" : escape(d.code_version)) << "</b></span></p></header>\n";
  o << "<nav class=\"toc\"><a href=\"#summary\">Summary</a><a href=\"#frequency\">Density vs "
       "frequency</a>"
       "<a href=\"#intensity\">Density vs Γ</a><a href=\"#traces\">Measured vibration</a>"
       "<a href=\"#psd\">Particle sizes</a><a href=\"#calibration\">Calibration</a>"
       "<a href=\"#experiments\">Experiments</a></nav>\n";
  summary_section(o, d);
  sweep_sections(o, d);
  trace_section(o, d);
  psd_section(o, d);
  calibration_section(o, d);
  experiments_section(o, d);
  o << "<footer>Generated by rigtwin " << escape(d.code_version)
    << ". Self-contained: inline SVG, no scripts, no network. Equations as numbered in Yang et "
       "al., "
       "<i>Materials</i> 2020 (Eq. 1 sine displacement, Eq. 8 packing density, Eq. 17 vibration "
       "intensity). "
       "Hover a point for its values.</footer>\n</main>\n</body>\n</html>\n";
  out << o.str();
}

std::string render_report_html(const ReportData& data) {
  std::ostringstream o;
  write_report_html(data, o);
  return o.str();
}

}  // namespace rigtwin::report
