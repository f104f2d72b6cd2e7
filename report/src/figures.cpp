// Builds the report's figures (see report_figures.hpp). Colours and markers follow the
// amplitude's index in the sweep, so one amplitude looks the same in Fig. 7/8 and Fig. 9.
#include "rigtwin/report/figures.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <rigtwin/model/kinematics.hpp>

#include "rigtwin/report/svg.hpp"

namespace rigtwin::report {
namespace {

using svg::escape;
using svg::format_fixed;

bool finite(double v) { return std::isfinite(v); }

std::string amplitude_label(double amplitude_m) { return "A = " + format_mm(amplitude_m); }

std::string density_text(double rho, double u) {
  std::string s = format_fixed(rho, 3);
  if (finite(u) && u > 0.0) s += " ± " + format_fixed(u, 3);
  return s;
}

std::string point_title(double amplitude_m, const DensityPoint& p, const char* what) {
  std::string s =
      amplitude_label(amplitude_m) + ", f = " + format_fixed(p.frequency_hz, 1) +
      " Hz, Γ = " + format_fixed(model::vibration_intensity(amplitude_m, p.frequency_hz), 2) +
      ": ρ = " + density_text(p.density, p.density_uncertainty) + " (" + what;
  if (!p.label.empty()) s += ", " + p.label;
  return s + ")";
}

/// x of a density point: frequency (Fig. 7/8) or Gamma (Fig. 9).
template <class XOf>
std::vector<svg::Point> density_points(double amplitude_m, const std::vector<DensityPoint>& in,
                                       XOf x_of, const char* what) {
  std::vector<svg::Point> out;
  for (const DensityPoint& p : in) {
    if (!finite(p.frequency_hz) || !finite(p.density)) continue;
    out.push_back({x_of(p), p.density, p.density_uncertainty, point_title(amplitude_m, p, what)});
  }
  std::sort(out.begin(), out.end(),
            [](const svg::Point& a, const svg::Point& b) { return a.x < b.x; });
  return out;
}

bool sweep_has_data(const DensitySweep& s) {
  for (const AmplitudeSeries& a : s.amplitudes)
    for (const auto* v : {&a.experiments, &a.simulations})
      for (const DensityPoint& p : *v)
        if (finite(p.frequency_hz) && finite(p.density)) return true;
  return false;
}

template <class XOf>
svg::Chart density_chart(const DensitySweep& sweep, XOf x_of, bool connect_experiments,
                         bool dashed_twin) {
  svg::Chart c;
  for (std::size_t i = 0; i < sweep.amplitudes.size(); ++i) {
    const AmplitudeSeries& a = sweep.amplitudes[i];
    if (!finite(a.amplitude_m)) continue;
    auto x_at = [&](const DensityPoint& p) { return x_of(a.amplitude_m, p); };
    svg::Series exp;
    exp.kind = svg::SeriesKind::scatter;
    exp.name = amplitude_label(a.amplitude_m) + " experiment";
    exp.colour = svg::palette_colour(i);
    exp.marker = svg::palette_marker(i);
    exp.connect = connect_experiments;
    exp.legend_rank = static_cast<int>(2 * i);
    exp.points = density_points(a.amplitude_m, a.experiments, x_at, "experiment, Eq. 8");
    svg::Series sim;
    sim.kind = svg::SeriesKind::line;
    sim.name = amplitude_label(a.amplitude_m) + " twin";
    sim.colour = exp.colour;
    sim.marker = exp.marker;
    sim.dashed = dashed_twin;
    sim.legend_rank = static_cast<int>(2 * i + 1);
    // Predictions carry their u as a band; single runs carry none.
    std::vector<DensityPoint> twin_points = a.simulations;
    for (DensityPoint& p : twin_points) {
      if (!p.prediction) p.density_uncertainty = 0.0;
    }
    sim.points = density_points(a.amplitude_m, twin_points, x_at, "twin");
    sim.band = std::any_of(twin_points.begin(), twin_points.end(), [](const DensityPoint& p) { return p.prediction; });
    if (sim.band) sim.name = amplitude_label(a.amplitude_m) + " twin ± u";
    c.series.push_back(std::move(sim));
    c.series.push_back(std::move(exp));
  }
  c.y.title = "Packing density ρ (–, volume fraction)";
  return c;
}

std::string sweep_title(const DensitySweep& s) {
  std::string t = s.name.empty() ? std::string("sweep") : s.name;
  if (!s.powder.empty() && s.name.find(s.powder) == std::string::npos) t += " (" + s.powder + ")";
  return t;
}

/// Piecewise-linear interpolation of sorted (x, y); nullopt outside the range.
std::optional<double> interpolate(const std::vector<svg::Point>& pts, double x) {
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const svg::Point& a = pts[k];
    const svg::Point& b = pts[k + 1];
    if (x < a.x || x > b.x) continue;
    if (b.x == a.x) return a.y;
    return a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
  }
  return std::nullopt;
}

}  // namespace

std::string format_mm(double metres, int decimals) {
  return format_fixed(metres * 1e3, decimals) + " mm";
}

std::optional<Figure> density_frequency_figure(const DensitySweep& sweep) {
  if (!sweep_has_data(sweep)) return std::nullopt;
  svg::Chart c = density_chart(
      sweep, [](double, const DensityPoint& p) { return p.frequency_hz; }, false, false);
  c.x.title = "Vibration frequency f (Hz)";
  c.aria_label = "Packing density against vibration frequency, " + sweep_title(sweep);
  Figure f;
  f.svg = svg::render_chart(c);
  f.caption_html =
      "<b>Packing density against frequency</b> for each amplitude, " + escape(sweep_title(sweep)) +
      ". Markers: experiments (Eq. 8), error bars ±1 standard uncertainty; lines with open "
      "markers: twin (DEM) runs at the same settings. Compare the paper's Fig. 7 and 8.";
  return f;
}

std::optional<GammaSpread> largest_gamma_spread(const DensitySweep& sweep) {
  // Prefer the experiments; fall back to the twin when fewer than two amplitudes were measured.
  for (const bool use_exp : {true, false}) {
    std::vector<std::pair<double, std::vector<svg::Point>>> curves;
    for (const AmplitudeSeries& a : sweep.amplitudes) {
      if (!finite(a.amplitude_m) || a.amplitude_m <= 0.0) continue;
      auto pts = density_points(
          a.amplitude_m, use_exp ? a.experiments : a.simulations,
          [&](const DensityPoint& p) {
            return model::vibration_intensity(a.amplitude_m, p.frequency_hz);
          },
          "");
      if (pts.size() >= 2) curves.emplace_back(a.amplitude_m, std::move(pts));
    }
    std::optional<GammaSpread> best;
    for (std::size_t i = 0; i < curves.size(); ++i)
      for (std::size_t j = i + 1; j < curves.size(); ++j) {
        const auto& [ai, pi] = curves[i];
        const auto& [aj, pj] = curves[j];
        const double lo = std::max(pi.front().x, pj.front().x);
        const double hi = std::min(pi.back().x, pj.back().x);
        if (!(hi > lo)) continue;
        for (int k = 0; k <= 64; ++k) {
          const double g = lo + (hi - lo) * k / 64.0;
          const auto yi = interpolate(pi, g), yj = interpolate(pj, g);
          if (!yi || !yj) continue;
          const double spread = std::abs(*yi - *yj);
          if (best && spread <= best->density_high - best->density_low) continue;
          const bool i_low = *yi < *yj;
          best = GammaSpread{g, i_low ? ai : aj, std::min(*yi, *yj), i_low ? aj : ai,
                             std::max(*yi, *yj)};
        }
      }
    if (best) return best;
  }
  return std::nullopt;
}

std::optional<Figure> density_gamma_figure(const DensitySweep& sweep) {
  if (!sweep_has_data(sweep)) return std::nullopt;
  svg::Chart c = density_chart(
      sweep,
      [](double a, const DensityPoint& p) { return model::vibration_intensity(a, p.frequency_hz); },
      true, true);
  c.x.title = "Vibration intensity Γ = A(2πf)²/g (–)";
  c.aria_label = "Packing density against vibration intensity, " + sweep_title(sweep);
  Figure f;
  f.caption_html =
      "<b>Packing density against vibration intensity Γ</b> (Eq. 17), " +
      escape(sweep_title(sweep)) +
      ". One colour and marker per amplitude, experiments joined in order of Γ, twin dashed.";
  if (const auto s = largest_gamma_spread(sweep)) {
    c.vlines.push_back({s->gamma, "same Γ = " + format_fixed(s->gamma, 2)});
    svg::Series mark;
    mark.kind = svg::SeriesKind::line;
    mark.name = "same Γ, different ρ";
    mark.colour = "#1d2330";
    mark.marker = svg::Marker::circle;
    mark.marker_size = 7.0;
    mark.legend_rank = 1000;
    const std::string at = "Γ = " + format_fixed(s->gamma, 2) + ": ρ = ";
    mark.points = {{s->gamma, s->density_low, 0.0,
                    at + format_fixed(s->density_low, 3) + " at " +
                        amplitude_label(s->amplitude_low_m) + " (interpolated)"},
                   {s->gamma, s->density_high, 0.0,
                    at + format_fixed(s->density_high, 3) + " at " +
                        amplitude_label(s->amplitude_high_m) + " (interpolated)"}};
    c.series.push_back(std::move(mark));
    f.caption_html += " <span class=\"finding\">Γ alone does not fix the density: at Γ = " +
                      format_fixed(s->gamma, 2) +
                      " the bed reaches ρ = " + format_fixed(s->density_low, 3) + " at " +
                      escape(amplitude_label(s->amplitude_low_m)) +
                      " but ρ = " + format_fixed(s->density_high, 3) + " at " +
                      escape(amplitude_label(s->amplitude_high_m)) +
                      " (curves interpolated in Γ), as the paper concludes from its Fig. 9.</span>";
  }
  f.svg = svg::render_chart(c);
  return f;
}

std::optional<Figure> trace_figure(const DisplacementTrace& tr) {
  const std::size_t n = std::min(tr.t_s.size(), tr.y_m.size());
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < n; ++i)
    if (finite(tr.t_s[i]) && finite(tr.y_m[i])) ok.push_back(i);
  if (ok.empty()) return std::nullopt;
  const bool fit_ok = finite(tr.fit_amplitude_m) && finite(tr.fit_frequency_hz) &&
                      finite(tr.fit_phase_rad) && finite(tr.fit_offset_m) &&
                      tr.fit_frequency_hz > 0.0;
  const auto fit_at = [&](double t) {
    return tr.fit_offset_m +
           tr.fit_amplitude_m *
               std::sin(2.0 * std::numbers::pi * tr.fit_frequency_hz * t + tr.fit_phase_rad);
  };
  double t0 = tr.t_s[ok.front()], t1 = t0;
  for (std::size_t i : ok) {
    t0 = std::min(t0, tr.t_s[i]);
    t1 = std::max(t1, tr.t_s[i]);
  }
  // Show about four periods: a whole 30 s run at 20 Hz would be a solid band.
  const double span = fit_ok ? std::min(t1 - t0, 4.0 / tr.fit_frequency_hz) : t1 - t0;
  const double tw = t0 + span;
  std::vector<std::size_t> in_window;
  for (std::size_t i : ok)
    if (tr.t_s[i] <= tw) in_window.push_back(i);
  const std::size_t stride = std::max<std::size_t>(1, (in_window.size() + 399) / 400);
  const std::string axis_name(1, tr.axis);

  svg::Series meas;
  meas.kind = svg::SeriesKind::scatter;
  meas.name = "measured, " + axis_name + " axis" +
              (stride > 1 ? " (1 in " + std::to_string(stride) + " samples)" : "");
  meas.colour = svg::palette_colour(0);
  meas.marker_size = 2.6;
  for (std::size_t k = 0; k < in_window.size(); k += stride) {
    const std::size_t i = in_window[k];
    meas.points.push_back({tr.t_s[i], tr.y_m[i] * 1e3, 0.0,
                           "t = " + format_fixed(tr.t_s[i], 4) +
                               " s, S = " + format_fixed(tr.y_m[i] * 1e3, 4) + " mm"});
  }
  svg::Chart c;
  c.height = 340.0;
  c.x.title = "Time t (s)";
  c.y.title = "Displacement S (mm)";
  c.aria_label = "Measured displacement and fitted sine, " + tr.label;
  c.series.push_back(std::move(meas));
  std::string fit_text = "no sine fit available";
  if (fit_ok) {
    fit_text = "A = " + format_mm(tr.fit_amplitude_m, 3) +
               ", f = " + format_fixed(tr.fit_frequency_hz, 2) +
               " Hz, φ = " + format_fixed(tr.fit_phase_rad, 2) + " rad, offset " +
               format_mm(tr.fit_offset_m, 3);
    svg::Series fit;
    fit.kind = svg::SeriesKind::line;
    fit.name = "fitted sine, Eq. 1";
    fit.colour = svg::palette_colour(1);
    fit.markers = false;
    fit.line_title = "fit: " + fit_text;
    for (int k = 0; k <= 320; ++k) {
      const double t = t0 + span * k / 320.0;
      fit.points.push_back({t, fit_at(t) * 1e3, 0.0, ""});
    }
    c.series.push_back(std::move(fit));
  }
  std::string caption = "<b>" + escape(tr.label.empty() ? "Displacement trace" : tr.label) +
                        "</b>, " + escape(axis_name) + " axis: " + escape(fit_text) + ".";
  if (fit_ok) {
    double ss = 0.0;
    for (std::size_t i : ok) ss += std::pow(tr.y_m[i] - fit_at(tr.t_s[i]), 2);
    caption += " RMS residual " +
               format_fixed(std::sqrt(ss / static_cast<double>(ok.size())) * 1e3, 4) + " mm over " +
               std::to_string(ok.size()) + " samples";
    if (span < t1 - t0 - 1e-12)
      caption +=
          "; the first " + format_fixed(span, 3) + " s of " + format_fixed(t1 - t0, 1) + " s shown";
    caption += ".";
  }
  Figure f;
  f.svg = svg::render_chart(c);
  f.caption_html = caption;
  return f;
}

std::optional<Figure> psd_figure(const PsdComparison& psd) {
  std::vector<double> d_um;
  for (double d : psd.sample_diameters_m)
    if (finite(d) && d > 0.0) d_um.push_back(d * 1e6);
  if (d_um.empty()) return std::nullopt;
  const auto [mn, mx] = std::minmax_element(d_um.begin(), d_um.end());
  const double n = static_cast<double>(d_um.size());
  // About sqrt(N) bins (6 ... 40), widened to a 1-2-5 width so the edges are round numbers.
  const double k = std::clamp(std::round(std::sqrt(n)), 6.0, 40.0);
  const double width = svg::nice_step(std::max(*mx - *mn, 1e-3) / k);
  const double first = std::floor(*mn / width) * width;
  const auto bins =
      static_cast<std::size_t>(std::max(1.0, std::ceil((*mx - first) / width + 1e-9)));
  std::vector<double> counts(bins, 0.0);
  for (double d : d_um)
    counts[std::min(bins - 1, static_cast<std::size_t>((d - first) / width))] += 1.0;
  const int dec = std::max(0, static_cast<int>(-std::floor(std::log10(width) + 1e-9)));

  svg::Series bars;
  bars.kind = svg::SeriesKind::bars;
  bars.name = "sampled diameters (N = " + std::to_string(d_um.size()) + ")";
  bars.colour = svg::palette_colour(0);
  for (std::size_t b = 0; b <= bins; ++b)
    bars.bar_edges.push_back(first + width * static_cast<double>(b));
  for (std::size_t b = 0; b < bins; ++b)
    bars.points.push_back({first + width * (static_cast<double>(b) + 0.5), counts[b], 0.0,
                           format_fixed(bars.bar_edges[b], dec) + "–" +
                               format_fixed(bars.bar_edges[b + 1], dec) +
                               " µm: " + format_fixed(counts[b], 0) + " particles"});
  svg::Chart c;
  c.height = 360.0;
  c.x.title = "Particle diameter d (µm)";
  c.y.title = "Particles per bin (count)";
  c.y.include_zero = true;
  c.aria_label = "Particle size histogram against the model, " + psd.powder;
  c.series.push_back(std::move(bars));
  const bool model_ok =
      !psd.model_diameter_m.empty() && psd.model_diameter_m.size() == psd.model_pdf_per_m.size();
  if (model_ok) {
    svg::Series m;
    m.kind = svg::SeriesKind::line;
    m.name = "model" + (psd.model_label.empty() ? std::string() : ": " + psd.model_label);
    m.colour = svg::palette_colour(1);
    m.markers = false;
    m.line_title = m.name + " (pdf × N × bin width)";
    // Expected count in a bin of width w (m) is N w q(d): the pdf scaled to the histogram.
    for (std::size_t i = 0; i < psd.model_diameter_m.size(); ++i)
      m.points.push_back(
          {psd.model_diameter_m[i] * 1e6, n * width * 1e-6 * psd.model_pdf_per_m[i], 0.0, ""});
    c.series.push_back(std::move(m));
  }
  Figure f;
  f.svg = svg::render_chart(c);
  f.caption_html = "<b>Particle size distribution</b>, " +
                   escape(psd.powder.empty() ? "powder" : psd.powder) + ": " +
                   std::to_string(d_um.size()) + " sampled diameters in bins of " +
                   format_fixed(width, dec) + " µm" +
                   (model_ok ? ", against the model pdf scaled to counts (N × bin width × q(d))."
                             : "; no model pdf given.");
  return f;
}

namespace {
std::optional<BestPoint> best_of(const DensitySweep& sweep, bool experiments) {
  std::optional<BestPoint> best;
  for (const AmplitudeSeries& a : sweep.amplitudes) {
    if (!finite(a.amplitude_m)) continue;
    for (const DensityPoint& p : experiments ? a.experiments : a.simulations) {
      if (!finite(p.frequency_hz) || !finite(p.density)) continue;
      if (best && p.density <= best->density) continue;
      best = BestPoint{a.amplitude_m, p.frequency_hz, p.density, p.density_uncertainty, p.label};
    }
  }
  return best;
}
}  // namespace

std::optional<BestPoint> best_experiment(const DensitySweep& sweep) { return best_of(sweep, true); }
std::optional<BestPoint> best_simulation(const DensitySweep& sweep) {
  return best_of(sweep, false);
}

}  // namespace rigtwin::report
