// Experiment tables of the report (see report_tables.hpp). Unknown values print as an em dash
// in a muted cell, never as NaN.
#include "rigtwin/report/tables.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "rigtwin/report/figures.hpp"
#include "rigtwin/report/svg.hpp"

namespace rigtwin::report {
namespace {

using svg::escape;
using svg::format_fixed;

const char* const cMissing = "<td class=\"na\">—</td>";

bool finite(double v) { return std::isfinite(v); }

std::string cell(const std::string& text) { return "<td>" + text + "</td>"; }

std::string num_cell(std::optional<double> v, int decimals, double scale = 1.0,
                     const std::string& unit = "") {
  if (!v || !finite(*v)) return cMissing;
  return cell(format_fixed(*v * scale, decimals) + unit);
}

std::string uncertain_text(const Uncertain& u, int decimals, double scale = 1.0) {
  std::string s = format_fixed(u.value * scale, decimals);
  if (finite(u.uncertainty) && u.uncertainty > 0.0)
    s += "<span class=\"pm\"> ± " + format_fixed(u.uncertainty * scale, decimals) + "</span>";
  return s;
}

std::string uncertain_cell(const std::optional<Uncertain>& u, int decimals, double scale = 1.0) {
  if (!u || !finite(u->value)) return cMissing;
  return cell(uncertain_text(*u, decimals, scale));
}

std::string signed_cell(std::optional<double> v, int decimals) {
  if (!v || !finite(*v)) return cMissing;
  return cell(std::string(*v > 0.0 ? "+" : "") + format_fixed(*v, decimals));
}

std::string prediction_cell(const ExperimentReport& e) {
  if (!e.prediction || !finite(e.prediction->value.value)) return cMissing;
  const TwinPredictionReport& p = *e.prediction;
  return "<td title=\"" + escape(p.law + ", " + std::to_string(p.replicas) + " replicas, " +
                                 (p.converged ? "converged" : "not converged") + ", " + std::to_string(p.particles) +
                                 " particles, at " + format_fixed(p.extrapolated_to_s, 0) + " s") +
         "\">" + uncertain_text(p.value, 3) + (p.converged ? "" : "<span class=\"muted\"> *</span>") + "</td>";
}

std::string z_cell(std::optional<double> z) {
  if (!z || !finite(*z)) return cMissing;
  return cell(std::string(*z > 0.0 ? "+" : "") + format_fixed(*z, 1) + " u<sub>c</sub>");
}

std::string experiment_name(const ExperimentReport& e) {
  std::string s = "Experiment " + std::to_string(e.id);
  if (!e.label.empty()) s += " — " + escape(e.label);
  return s;
}

std::string axis_table(const ExperimentReport& e) {
  if (e.axes.empty()) return "<p class=\"muted\">No axis settings or measurements recorded.</p>";
  std::ostringstream o;
  o << "<table class=\"axes\"><thead><tr><th>Axis</th><th>Inverter f (Hz)</th><th>Eccentric "
       "setting</th>"
       "<th>Measured A (mm)</th><th>Measured f (Hz)</th><th>Measured φ (rad)</th>"
       "<th>Motor-model f (Hz)</th><th>Slip (%)</th></tr></thead><tbody>";
  for (const AxisReport& a : e.axes) {
    o << "<tr><td>" << escape(std::string(1, a.axis)) << "</td>";
    if (a.settings) {
      o << num_cell(a.settings->inverter_frequency_hz, 1)
        << num_cell(a.settings->eccentric_setting, 1);
    } else {
      o << cMissing << cMissing;
    }
    if (a.measured) {
      o << uncertain_cell(a.measured->amplitude_m, 3, 1e3)
        << uncertain_cell(a.measured->frequency_hz, 2) << uncertain_cell(a.measured->phase_rad, 2);
    } else {
      o << cMissing << cMissing << cMissing;
    }
    o << num_cell(a.motor_model_frequency_hz, 2) << num_cell(a.motor_model_slip, 1, 100.0)
      << "</tr>";
  }
  o << "</tbody></table>";
  return o.str();
}

std::string density_table(const ExperimentReport& e) {
  const SimulatedDensities sim = e.simulated.value_or(SimulatedDensities{});
  std::ostringstream o;
  o << "<table class=\"density\"><thead><tr><th>Eq. 8 before</th><th>Eq. 8 after</th>"
       "<th>Twin A (5 mm)</th><th>Twin B (14 mm)</th><th>Twin C (23 mm)</th><th>Twin bulk</th>"
       "<th>Twin predicted</th><th>Twin − exp.</th><th>(Twin − exp.) / u<sub>c</sub></th><th>Twin run time</th>"
       "</tr></thead><tbody><tr>"
    << uncertain_cell(e.density_before, 3) << uncertain_cell(e.density_after, 3)
    << num_cell(sim.position_a, 3) << num_cell(sim.position_b, 3) << num_cell(sim.position_c, 3)
    << num_cell(sim.bulk, 3) << prediction_cell(e) << signed_cell(twin_minus_experiment(e), 3)
    << z_cell(twin_minus_experiment_in_u(e));
  if (sim.run_time_s && finite(*sim.run_time_s)) {
    o << cell(format_duration(*sim.run_time_s));
  } else {
    o << cMissing;
  }
  o << "</tr></tbody></table>";
  return o.str();
}

std::string overview_table(const ReportData& d) {
  std::ostringstream o;
  o << "<table class=\"overview\"><thead><tr><th>Experiment</th><th class=\"t\">Powder</th><th "
       "class=\"t\">Container</th>"
       "<th>ρ after (Eq. 8)</th><th>ρ twin predicted</th><th>Twin − exp.</th><th>(Twin − exp.) / u<sub>c</sub></th>"
       "</tr></thead><tbody>";
  bool any_unconverged = false;
  for (const ExperimentReport& e : d.experiments) {
    any_unconverged = any_unconverged || (e.prediction && !e.prediction->converged);
    std::optional<double> bulk;
    if (e.simulated) bulk = e.simulated->bulk;
    o << "<tr><td><a href=\"#exp-" << e.id << "\">" << e.id << "</a>"
      << (e.label.empty() ? "" : " <span class=\"muted\">" + escape(e.label) + "</span>") << "</td>"
      << "<td class=\"t\">" << escape(e.powder) << "</td><td class=\"t\">" << escape(e.container)
      << "</td>" << uncertain_cell(e.density_after, 3)
      << (e.prediction ? prediction_cell(e) : num_cell(bulk, 3)) << signed_cell(twin_minus_experiment(e), 3)
      << z_cell(twin_minus_experiment_in_u(e)) << "</tr>";
  }
  o << "</tbody></table>";
  o << "<p class=\"muted small\">ρ twin predicted: the twin's Eq. 8 bulk density extrapolated to the experiment's "
       "vibration duration, mean of its replicas ± standard uncertainty (replica scatter, fit and choice of "
       "compaction law); without a prediction, the last twin run's final value. u<sub>c</sub> = √(u<sub>twin</sub>² "
       "+ u<sub>exp</sub>²)."
    << (any_unconverged ? " * not converged: a replica reached its cap before the stop rule was met." : "")
    << "</p>";
  return o.str();
}

}  // namespace

std::optional<double> twin_minus_experiment(const ExperimentReport& e) {
  if (!e.density_after) return std::nullopt;
  double twin = std::numeric_limits<double>::quiet_NaN();
  if (e.prediction) {
    twin = e.prediction->value.value;
  } else if (e.simulated && e.simulated->bulk) {
    twin = *e.simulated->bulk;
  }
  const double d = twin - e.density_after->value;
  return finite(d) ? std::optional<double>(d) : std::nullopt;
}

std::optional<double> twin_minus_experiment_in_u(const ExperimentReport& e) {
  if (!e.prediction || !e.density_after) return std::nullopt;
  const double ut = e.prediction->value.uncertainty;
  const double ue = finite(e.density_after->uncertainty) ? e.density_after->uncertainty : 0.0;
  const double uc = std::hypot(ut, ue);
  const auto d = twin_minus_experiment(e);
  if (!d || !finite(uc) || !(uc > 0.0)) return std::nullopt;
  return *d / uc;
}

std::string format_duration(double seconds) {
  if (!finite(seconds) || seconds < 0.0) return "—";
  if (seconds < 60.0) return format_fixed(seconds, seconds < 10.0 ? 2 : 1) + " s";
  const auto total = static_cast<long long>(std::llround(seconds));
  char buf[48];
  if (total < 3600) {
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", total / 3600, (total % 3600) / 60);
  }
  return buf;
}

std::string experiment_tables_html(const ReportData& d) {
  if (d.experiments.empty()) return {};
  std::ostringstream o;
  o << "<h3 class=\"sub\">Overview</h3>" << overview_table(d);
  for (const ExperimentReport& e : d.experiments) {
    o << "<div class=\"exp\" id=\"exp-" << e.id << "\"><h3>" << experiment_name(e) << "</h3>"
      << "<p class=\"exp-meta\"><span>Powder <b>" << (e.powder.empty() ? "—" : escape(e.powder))
      << "</b></span>"
      << "<span>Container <b>" << (e.container.empty() ? "—" : escape(e.container))
      << "</b></span></p>" << axis_table(e) << density_table(e);
    if (!e.simulated)
      o << "<p class=\"muted small\">No twin run linked yet: <code>rigtwin twin run --db FILE "
           "--experiment "
        << e.id << "</code></p>";
    o << "</div>";
  }
  return o.str();
}

}  // namespace rigtwin::report
