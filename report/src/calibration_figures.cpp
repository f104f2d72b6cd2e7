// The calibration section's figures (see calibration_figures.hpp).
#include "rigtwin/report/calibration_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rigtwin/report/svg.hpp"

namespace rigtwin::report {

namespace {

using svg::escape;
using svg::format_fixed;

/// A value in a parameter's unit, readable: surface energy in mJ/m2, the rest as they are.
std::string parameter_value(const CalibrationParameterReport& p, double v) {
  if (p.unit == "J/m2") return format_fixed(v * 1e3, 3) + " mJ/m²";
  return format_fixed(v, 3);
}

/// Viridis-like ramp (perceptually ordered, colour-blind safe) at t in [0, 1].
std::string ramp_colour(double t) {
  static constexpr double cStops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  auto c = [&](int k) { return static_cast<int>(std::lround(cStops[i][k] + f * (cStops[i + 1][k] - cStops[i][k]))); };
  return fmt::format("#{:02x}{:02x}{:02x}", c(0), c(1), c(2));
}

}  // namespace

std::optional<Figure> calibration_parameters_figure(const CalibrationReport& c) {
  if (c.parameters.empty()) return std::nullopt;
  const double row_h = 46.0, left = 170.0, right = 40.0, width = 880.0, top = 20.0;
  const double plot_w = width - left - right;
  const double height = top + row_h * static_cast<double>(c.parameters.size()) + 30.0;
  std::ostringstream o;
  o << fmt::format("<svg viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"{}\" font-size=\"12.5\">", width, height,
                   escape(fmt::format("calibration {}: prior against posterior", c.id)));
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    const CalibrationParameterReport& p = c.parameters[i];
    const double y = top + row_h * static_cast<double>(i) + row_h / 2.0;
    const double span = p.prior_hi - p.prior_lo;
    auto x = [&](double v) { return left + plot_w * (span > 0.0 ? (v - p.prior_lo) / span : 0.5); };
    o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"13.5\" fill=\"#1d2330\">{}</text>", left - 12.0, y + 4.0,
                     escape(p.name));
    // The prior: the whole box, light.
    o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"14\" fill=\"#e8edf3\"><title>{}</title>"
                     "</rect>",
                     x(p.prior_lo), y - 7.0, x(p.prior_hi) - x(p.prior_lo),
                     escape(fmt::format("prior (uniform) {} to {}", parameter_value(p, p.prior_lo),
                                        parameter_value(p, p.prior_hi))));
    o << fmt::format("<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#0072B2\" "
                     "stroke-width=\"2\"><title>{}</title></line>",
                     x(p.ci95_lo), x(p.ci95_hi), y, y,
                     escape(fmt::format("95 % interval {} to {}", parameter_value(p, p.ci95_lo),
                                        parameter_value(p, p.ci95_hi))));
    o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"8\" fill=\"#0072B2\"><title>{}</title>"
                     "</rect>",
                     x(p.ci68_lo), y - 4.0, std::max(1.0, x(p.ci68_hi) - x(p.ci68_lo)),
                     escape(fmt::format("68 % interval {} to {}", parameter_value(p, p.ci68_lo),
                                        parameter_value(p, p.ci68_hi))));
    o << fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"5\" fill=\"#D55E00\"><title>{}</title></circle>", x(p.mean),
                     y, escape(fmt::format("posterior mean {} (sd {})", parameter_value(p, p.mean),
                                           parameter_value(p, p.sd))));
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", x(p.prior_lo), y + 22.0,
                     escape(parameter_value(p, p.prior_lo)));
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", x(p.prior_hi),
                     y + 22.0, escape(parameter_value(p, p.prior_hi)));
  }
  o << "</svg>\n";
  Figure f;
  f.svg = o.str();
  f.caption_html = escape(fmt::format(
      "Calibration {} of {}{}: each parameter's uniform prior (grey box) against its posterior — the 95 % interval "
      "(line), the 68 % interval (bar) and the mean (dot); {} twin runs.",
      c.id, c.powder, c.active ? " (active)" : "", c.runs));
  if (std::isfinite(c.surrogate_rmse)) {
    f.caption_html += escape(fmt::format(" Surrogate against held-out runs (leave-one-out): rmse {:.4f}, {:.0f} % "
                                         "within 2 sd.",
                                         c.surrogate_rmse, 100.0 * c.surrogate_within_2sd));
  }
  return f;
}

std::string calibration_experiments_table(const CalibrationReport& c) {
  if (c.experiments.empty()) return {};
  std::ostringstream o;
  o << "<table><thead><tr><th>experiment</th><th>measured (Eq. 8)</th><th>calibrated twin</th>"
       "<th>(measured − twin) / u<sub>c</sub></th></tr></thead><tbody>";
  for (const CalibrationExperimentReport& e : c.experiments) {
    o << fmt::format("<tr><td>{}</td><td>{} ± {}</td><td>{} ± {}</td><td>{}</td></tr>", e.experiment_id,
                     format_fixed(e.measured.value, 4), format_fixed(e.measured.uncertainty, 4),
                     format_fixed(e.calibrated.value, 4), format_fixed(e.calibrated.uncertainty, 4),
                     format_fixed(e.residual_z, 2));
  }
  o << "</tbody></table>\n";
  return o.str();
}

std::optional<Figure> density_map_figure(const DensityMap& m) {
  if (m.cells_a <= 0 || m.cells_f <= 0 || m.mean.size() != static_cast<std::size_t>(m.cells_a * m.cells_f)) {
    return std::nullopt;
  }
  const double left = 70.0, top = 20.0, plot_w = 640.0, plot_h = 360.0, width = 880.0, height = 430.0;
  const auto [lo_it, hi_it] = std::minmax_element(m.mean.begin(), m.mean.end());
  const double lo = *lo_it, hi = *hi_it, range = hi > lo ? hi - lo : 1.0;
  auto px = [&](double f_hz) { return left + plot_w * (f_hz - m.f_lo_hz) / (m.f_hi_hz - m.f_lo_hz); };
  auto py = [&](double a_m) { return top + plot_h * (1.0 - (a_m - m.a_lo_m) / (m.a_hi_m - m.a_lo_m)); };
  const double cw = plot_w / m.cells_f, ch = plot_h / m.cells_a;
  std::ostringstream o;
  o << fmt::format("<svg viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"{}\" font-size=\"12.5\">", width, height,
                   escape("predicted packing density over amplitude and frequency: " + m.name));
  for (int ia = 0; ia < m.cells_a; ++ia) {
    for (int jf = 0; jf < m.cells_f; ++jf) {
      const std::size_t k = static_cast<std::size_t>(ia * m.cells_f + jf);
      const double a = m.a_lo_m + (ia + 0.5) / m.cells_a * (m.a_hi_m - m.a_lo_m);
      const double f = m.f_lo_hz + (jf + 0.5) / m.cells_f * (m.f_hi_hz - m.f_lo_hz);
      o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\"><title>{}</title>"
                       "</rect>",
                       left + jf * cw, top + (m.cells_a - 1 - ia) * ch, cw + 0.3, ch + 0.3,
                       ramp_colour((m.mean[k] - lo) / range),
                       escape(fmt::format("A {} mm, f {} Hz: {} ± {}", format_fixed(a * 1e3, 3), format_fixed(f, 1),
                                          format_fixed(m.mean[k], 4), format_fixed(m.sd[k], 4))));
    }
  }
  for (const DensityMap::Mark& r : m.runs) {
    o << fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"none\" stroke=\"#ffffff\" "
                     "stroke-width=\"1.5\"><title>{}</title></circle>",
                     px(r.frequency_hz), py(r.amplitude_m),
                     escape(fmt::format("{}: A {} mm, f {} Hz, {} ± {}", r.label, format_fixed(r.amplitude_m * 1e3, 3),
                                        format_fixed(r.frequency_hz, 2), format_fixed(r.density, 4),
                                        format_fixed(r.u, 4))));
  }
  for (const DensityMap::Mark& e : m.experiments) {
    const double x = px(e.frequency_hz), y = py(e.amplitude_m);
    o << fmt::format("<path d=\"M{:.1f},{:.1f} l6,10 h-12 z\" fill=\"#E69F00\" stroke=\"#000\" stroke-width=\"0.8\">"
                     "<title>{}</title></path>",
                     x, y - 6.0,
                     escape(fmt::format("{} (measured): A {} mm, f {} Hz, {} ± {}", e.label,
                                        format_fixed(e.amplitude_m * 1e3, 3), format_fixed(e.frequency_hz, 2),
                                        format_fixed(e.density, 4), format_fixed(e.u, 4))));
  }
  if (m.optimum) {
    const double x = px(m.optimum->frequency_hz), y = py(m.optimum->amplitude_m);
    o << fmt::format("<path d=\"M{0:.1f},{1:.1f} m0,-9 l2.6,6.2 6.6,0.5 -5,4.3 1.6,6.5 -5.8,-3.5 -5.8,3.5 1.6,-6.5 "
                     "-5,-4.3 6.6,-0.5 z\" fill=\"#D55E00\" stroke=\"#fff\" stroke-width=\"1\"><title>{2}</title></path>",
                     x, y,
                     escape(fmt::format("optimum: A {} mm, f {} Hz, predicted {} ± {}",
                                        format_fixed(m.optimum->amplitude_m * 1e3, 3),
                                        format_fixed(m.optimum->frequency_hz, 2), format_fixed(m.optimum->density, 4),
                                        format_fixed(m.optimum->u, 4))));
  }
  // Axes and the colour scale.
  o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#555\"/>", left, top,
                   plot_w, plot_h);
  const svg::Ticks tf = svg::nice_ticks(m.f_lo_hz, m.f_hi_hz, 6), ta = svg::nice_ticks(m.a_lo_m * 1e3, m.a_hi_m * 1e3, 5);
  for (const double v : tf.values) {
    if (v < m.f_lo_hz - 1e-9 || v > m.f_hi_hz + 1e-9) continue;
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", px(v),
                     top + plot_h + 16.0, format_fixed(v, tf.decimals));
  }
  for (const double v : ta.values) {
    if (v < m.a_lo_m * 1e3 - 1e-9 || v > m.a_hi_m * 1e3 + 1e-9) continue;
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", left - 6.0,
                     py(v * 1e-3) + 4.0, format_fixed(v, ta.decimals));
  }
  o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"13.5\" fill=\"#1d2330\">Frequency f (Hz)</text>",
                   left + plot_w / 2.0, top + plot_h + 36.0);
  o << fmt::format("<text x=\"16\" y=\"{:.1f}\" transform=\"rotate(-90 16 {:.1f})\" text-anchor=\"middle\" "
                   "font-size=\"13.5\" fill=\"#1d2330\">Amplitude A (mm)</text>",
                   top + plot_h / 2.0, top + plot_h / 2.0);
  const double sx = left + plot_w + 40.0;
  for (int i = 0; i < 20; ++i) {
    o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"18\" height=\"{:.2f}\" fill=\"{}\"/>", sx,
                     top + plot_h * (1.0 - (i + 1) / 20.0), plot_h / 20.0 + 0.3, ramp_colour((i + 0.5) / 20.0));
  }
  o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", sx + 24.0, top + 10.0, format_fixed(hi, 3));
  o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11.5\" fill=\"#4a5260\">{}</text>", sx + 24.0, top + plot_h, format_fixed(lo, 3));
  o << "</svg>\n";
  double max_sd = 0.0;
  for (const double s : m.sd) max_sd = std::max(max_sd, s);
  Figure f;
  f.svg = o.str();
  f.caption_html = escape(fmt::format(
      "{}: the twin's predicted packing density over the box its {} runs span (the surrogate's mean; hover for its "
      "sd, at most {}). Circles: the runs; star: the optimum{}; triangles: the experiments of this powder in this "
      "container at their measured vibration ({}).",
      m.name, m.runs.size(), format_fixed(max_sd, 4),
      m.optimum ? fmt::format(" (A {} mm, f {} Hz, {} ± {})", format_fixed(m.optimum->amplitude_m * 1e3, 3),
                              format_fixed(m.optimum->frequency_hz, 1), format_fixed(m.optimum->density, 4),
                              format_fixed(m.optimum->u, 4))
                : std::string(),
      m.experiments.size()));
  return f;
}

}  // namespace rigtwin::report
