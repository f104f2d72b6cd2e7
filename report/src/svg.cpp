// SVG chart writer for the report (see report_svg.hpp). Layout: legend band on top, plot area
// with light grid, tick labels and axis titles outside it. Coordinates are printed with one
// decimal, which is sub-pixel at any printable size.
#include "rigtwin/report/svg.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace rigtwin::report::svg {
namespace {

constexpr double cLegendRowHeight = 20.0;
constexpr double cMarginLeft = 76.0;
constexpr double cMarginRight = 22.0;
constexpr double cMarginBottom = 54.0;
constexpr double cTextCharWidth = 6.9;  // average advance of a 12.5 px sans-serif glyph

bool finite(double v) { return std::isfinite(v); }

std::string px(double v) { return format_fixed(v, 1); }

/// Code points, not bytes, so "µm" and "Γ" count once.
std::size_t text_length(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0u) != 0x80u; }));
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!finite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return lo > hi; }
};

bool point_ok(const Point& p) { return finite(p.x) && finite(p.y); }

void collect(const Chart& c, Range& xr, Range& yr) {
  for (const Series& s : c.series) {
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const Point& p = s.points[i];
      if (!point_ok(p)) continue;
      if (s.kind == SeriesKind::bars && i + 1 < s.bar_edges.size()) {
        xr.add(s.bar_edges[i]);
        xr.add(s.bar_edges[i + 1]);
      } else {
        xr.add(p.x);
      }
      yr.add(p.y);
      if (finite(p.y_err) && p.y_err > 0.0) {
        yr.add(p.y - p.y_err);
        yr.add(p.y + p.y_err);
      }
    }
  }
  for (const VLine& v : c.vlines) xr.add(v.x);
}

/// Axis domain: the data range padded by 3 % (so edge points do not sit on the frame), then
/// widened to the covering nice ticks. Fixed bounds and include_zero override the padding.
Ticks axis_ticks(const Axis& a, Range r, bool pad) {
  if (a.include_zero) {
    r.add(0.0);
  }
  if (r.empty()) {
    r.lo = 0.0;
    r.hi = 1.0;
  }
  double lo = a.min.value_or(r.lo);
  double hi = a.max.value_or(r.hi);
  if (pad && hi > lo) {
    // Never pad across zero: a time or Gamma axis starting at 0 must not show negative ticks.
    const double d = 0.03 * (hi - lo);
    if (!a.min && !(a.include_zero && lo == 0.0)) lo = lo >= 0.0 ? std::max(0.0, lo - d) : lo - d;
    if (!a.max) hi = hi <= 0.0 ? std::min(0.0, hi + d) : hi + d;
  }
  Ticks t = nice_ticks(lo, hi);
  // With a fixed bound keep the frame at the bound, ticks inside it.
  if (a.min || a.max) {
    const double flo = a.min.value_or(t.values.front());
    const double fhi = a.max.value_or(t.values.back());
    std::vector<double> kept;
    for (double v : t.values)
      if (v >= flo - 1e-9 * t.step && v <= fhi + 1e-9 * t.step) kept.push_back(v);
    t.values = kept.empty() ? std::vector<double>{flo, fhi} : kept;
    t.values.front() = std::min(t.values.front(), flo);
    t.values.back() = std::max(t.values.back(), fhi);
  }
  return t;
}

std::string marker_mark(Marker m, double cx, double cy, double r, const std::string& fill,
                        const std::string& stroke, double stroke_width) {
  std::ostringstream o;
  const std::string style = " fill=\"" + fill + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
                            format_fixed(stroke_width, 1) + "\"";
  switch (m) {
    case Marker::circle:
      o << "<circle cx=\"" << px(cx) << "\" cy=\"" << px(cy) << "\" r=\"" << px(r) << "\"" << style;
      break;
    case Marker::square: {
      const double h = r * 0.88;
      o << "<path d=\"M" << px(cx - h) << ' ' << px(cy - h) << "H" << px(cx + h) << "V"
        << px(cy + h) << "H" << px(cx - h) << "Z\"" << style;
      break;
    }
    case Marker::diamond: {
      const double h = r * 1.25;
      o << "<path d=\"M" << px(cx) << ' ' << px(cy - h) << "L" << px(cx + h) << ' ' << px(cy) << "L"
        << px(cx) << ' ' << px(cy + h) << "L" << px(cx - h) << ' ' << px(cy) << "Z\"" << style;
      break;
    }
    case Marker::triangle_up:
    case Marker::triangle_down: {
      const double h = r * 1.2;
      const double s = m == Marker::triangle_up ? 1.0 : -1.0;
      o << "<path d=\"M" << px(cx) << ' ' << px(cy - s * h) << "L" << px(cx + h) << ' '
        << px(cy + s * 0.8 * h) << "L" << px(cx - h) << ' ' << px(cy + s * 0.8 * h) << "Z\""
        << style;
      break;
    }
  }
  return o.str();
}

/// A mark with its hover title: <circle ...><title>..</title></circle> (or <path>).
std::string titled(const std::string& open_tag, const std::string& title) {
  const bool circle = open_tag.rfind("<circle", 0) == 0;
  if (title.empty()) return open_tag + "/>";
  return open_tag + "><title>" + escape(title) + "</title></" + (circle ? "circle>" : "path>");
}

struct Frame {
  double left, top, width, height;
  Ticks xt, yt;
  [[nodiscard]] double sx(double x) const {
    return left + (x - xt.values.front()) / (xt.values.back() - xt.values.front()) * width;
  }
  [[nodiscard]] double sy(double y) const {
    return top + height - (y - yt.values.front()) / (yt.values.back() - yt.values.front()) * height;
  }
};

std::string dash_attr(bool dashed) { return dashed ? " stroke-dasharray=\"6 4\"" : ""; }

void render_series(std::ostringstream& o, const Series& s, const Frame& f) {
  o << "<g class=\"series\" data-name=\"" << escape(s.name) << "\">";
  std::vector<const Point*> pts;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if (point_ok(s.points[i])) {
      pts.push_back(&s.points[i]);
      idx.push_back(i);
    }
  if (s.kind == SeriesKind::bars) {
    const double y0 = f.sy(std::max(0.0, f.yt.values.front()));
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const std::size_t i = idx[k];
      if (i + 1 >= s.bar_edges.size() || !finite(s.bar_edges[i]) || !finite(s.bar_edges[i + 1]))
        continue;
      const double xa = f.sx(s.bar_edges[i]) + 0.5;
      const double xb = f.sx(s.bar_edges[i + 1]) - 0.5;
      const double yt = f.sy(pts[k]->y);
      const std::string tag = "<path class=\"bar\" d=\"M" + px(xa) + ' ' + px(y0) + "V" + px(yt) +
                              "H" + px(xb) + "V" + px(y0) + "Z\" fill=\"" + s.colour +
                              "\" fill-opacity=\"0.55\" stroke=\"" + s.colour +
                              "\" stroke-width=\"0.8\"";
      o << titled(tag, pts[k]->title);
    }
    o << "</g>\n";
    return;
  }
  // An uncertainty band under a line: the polygon y + u forward, y - u back (points without a u
  // lie on the line).
  if (s.kind == SeriesKind::line && s.band && pts.size() >= 2) {
    auto u_of = [](const Point* p) { return finite(p->y_err) && p->y_err > 0.0 ? p->y_err : 0.0; };
    std::string d;
    for (std::size_t k = 0; k < pts.size(); ++k)
      d += (k == 0 ? "M" : "L") + px(f.sx(pts[k]->x)) + ' ' + px(f.sy(pts[k]->y + u_of(pts[k])));
    for (std::size_t k = pts.size(); k-- > 0;) d += "L" + px(f.sx(pts[k]->x)) + ' ' + px(f.sy(pts[k]->y - u_of(pts[k])));
    o << "<path class=\"band\" d=\"" << d << "Z\" fill=\"" << s.colour << "\" fill-opacity=\"0.15\" stroke=\"none\"/>";
  }
  // Error bars first so markers sit on top of them.
  std::string err;
  for (const Point* p : pts) {
    if (s.band) break;
    if (!finite(p->y_err) || p->y_err <= 0.0) continue;
    const double x = f.sx(p->x), ya = f.sy(p->y - p->y_err), yb = f.sy(p->y + p->y_err);
    err += "M" + px(x) + ' ' + px(ya) + "V" + px(yb) + "M" + px(x - 3.5) + ' ' + px(ya) + "H" +
           px(x + 3.5) + "M" + px(x - 3.5) + ' ' + px(yb) + "H" + px(x + 3.5);
  }
  if (!err.empty())
    o << "<path class=\"errbar\" d=\"" << err << "\" fill=\"none\" stroke=\"" << s.colour
      << "\" stroke-width=\"1.2\"/>";
  const bool is_line = s.kind == SeriesKind::line;
  if ((is_line || s.connect) && pts.size() >= 2) {
    std::string d;
    for (std::size_t k = 0; k < pts.size(); ++k)
      d += (k == 0 ? "M" : "L") + px(f.sx(pts[k]->x)) + ' ' + px(f.sy(pts[k]->y));
    const std::string tag = "<path class=\"line\" d=\"" + d + "\" fill=\"none\" stroke=\"" +
                            s.colour + "\" stroke-width=\"" + (is_line ? "2.2" : "1.2") +
                            "\" stroke-linejoin=\"round\"" +
                            (is_line ? "" : " stroke-opacity=\"0.7\"") + dash_attr(s.dashed);
    o << titled(tag, s.line_title);
  }
  if (!is_line || s.markers || pts.size() == 1) {
    for (const Point* p : pts) {
      const bool hollow = is_line;
      const std::string tag = marker_mark(
          s.marker, f.sx(p->x), f.sy(p->y), hollow ? s.marker_size * 0.8 : s.marker_size,
          hollow ? "#ffffff" : s.colour, hollow ? s.colour : "#ffffff", hollow ? 1.8 : 1.0);
      o << titled(tag, p->title);
    }
  }
  o << "</g>\n";
}

/// One legend glyph (28 px wide) at (x, y-centre).
void legend_swatch(std::ostringstream& o, const Series& s, double x, double y) {
  if (s.kind == SeriesKind::bars) {
    o << "<rect x=\"" << px(x + 4) << "\" y=\"" << px(y - 6)
      << "\" width=\"20\" height=\"12\" fill=\"" << s.colour << "\" fill-opacity=\"0.55\" stroke=\""
      << s.colour << "\"/>";
    return;
  }
  const bool is_line = s.kind == SeriesKind::line;
  if (is_line || s.connect)
    o << "<path d=\"M" << px(x) << ' ' << px(y) << "H" << px(x + 28) << "\" stroke=\"" << s.colour
      << "\" stroke-width=\"" << (is_line ? "2.2" : "1.2") << "\"" << dash_attr(s.dashed) << "/>";
  if (!is_line) {
    o << "<path d=\"M" << px(x + 14) << ' ' << px(y - 7) << "V" << px(y + 7) << "\" stroke=\""
      << s.colour << "\" stroke-width=\"1.2\"/>";
  }
  if (!is_line || s.markers)
    o << marker_mark(s.marker, x + 14, y, is_line ? s.marker_size * 0.8 : s.marker_size,
                     is_line ? "#ffffff" : s.colour, is_line ? s.colour : "#ffffff",
                     is_line ? 1.8 : 1.0)
      << "/>";
}

}  // namespace

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' && c != '\r') break;
        out += c;
    }
  }
  return out;
}

std::string format_fixed(double value, int decimals) {
  if (!finite(value)) return "n/a";
  decimals = std::clamp(decimals, 0, 12);
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, value);
  std::string s(buf.data());
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

double nice_step(double raw_step) {
  if (!finite(raw_step) || raw_step <= 0.0) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw_step)));
  const double norm = raw_step / mag;
  // Nearest of 1, 2, 5, 10 on a log scale (thresholds ~ their geometric means, Heckbert 1990).
  const double m = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  return m * mag;
}

Ticks nice_ticks(double lo, double hi, int target_count) {
  if (!finite(lo) || !finite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi < lo) std::swap(lo, hi);
  if (!finite(hi - lo)) {  // |range| beyond double: nothing sensible to tick, keep it printable
    lo = 0.0;
    hi = 1.0;
  }
  // A range below ~1e-9 of its magnitude would need ticks finer than double resolution.
  if (hi - lo <= 1e-9 * std::max(std::abs(lo), std::abs(hi))) {
    const double d = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= d;
    hi += d;
  }
  target_count = std::clamp(target_count, 2, 50);
  Ticks t;
  // Heckbert-style: round the raw step to 1-2-5, then cover [lo, hi] with whole steps.
  t.step = nice_step((hi - lo) / target_count);
  const double first = std::floor(lo / t.step + 1e-9);
  const double last = std::ceil(hi / t.step - 1e-9);
  for (double i = first; i <= last + 0.5; i += 1.0) t.values.push_back(i * t.step);
  if (t.values.size() < 2) t.values.push_back((last + 1.0) * t.step);
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  return t;
}

const std::string& palette_colour(std::size_t index) {
  // Okabe, M. & Ito, K. (2008) "Color Universal Design": blue, vermillion, bluish green,
  // reddish purple, orange, sky blue, black, yellow.
  static const std::array<std::string, 8> cColours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                      "#E69F00", "#56B4E9", "#000000", "#F0E442"};
  return cColours[index % cColours.size()];
}

Marker palette_marker(std::size_t index) {
  static constexpr std::array<Marker, 5> cMarkers = {
      Marker::circle, Marker::square, Marker::diamond, Marker::triangle_up, Marker::triangle_down};
  return cMarkers[index % cMarkers.size()];
}

std::size_t drawable_points(const Series& series) {
  return static_cast<std::size_t>(
      std::count_if(series.points.begin(), series.points.end(), point_ok));
}

std::string render_chart(const Chart& c) {
  std::vector<const Series*> drawn;
  for (const Series& s : c.series)
    if (drawable_points(s) > 0) drawn.push_back(&s);
  std::vector<const Series*> legend = drawn;
  std::stable_sort(legend.begin(), legend.end(), [](const Series* a, const Series* b) {
    return a->legend_rank < b->legend_rank;
  });

  // Legend rows: items flow left to right and wrap at the plot width.
  const double plot_w = std::max(100.0, c.width - cMarginLeft - cMarginRight);
  std::vector<std::pair<double, double>> legend_pos;  // (x, row) per drawn series
  double lx = 0.0;
  double row = 0.0;
  for (const Series* s : legend) {
    const double w = 28.0 + 7.0 + static_cast<double>(text_length(s->name)) * cTextCharWidth + 22.0;
    if (lx > 0.0 && lx + w > plot_w) {
      lx = 0.0;
      row += 1.0;
    }
    legend_pos.emplace_back(lx, row);
    lx += w;
  }
  const double legend_h = drawn.empty() ? 0.0 : (row + 1.0) * cLegendRowHeight;
  const double top = 14.0 + legend_h + 10.0;

  Range xr, yr;
  collect(c, xr, yr);
  const bool bars = std::any_of(drawn.begin(), drawn.end(),
                                [](const Series* s) { return s->kind == SeriesKind::bars; });
  Frame f{cMarginLeft,
          top,
          plot_w,
          std::max(80.0, c.height - top - cMarginBottom),
          axis_ticks(c.x, xr, !bars),
          axis_ticks(c.y, yr, true)};

  std::ostringstream o;
  o << "<svg class=\"chart\" viewBox=\"0 0 " << px(c.width) << ' ' << px(c.height)
    << "\" role=\"img\" aria-label=\"" << escape(c.aria_label) << "\" font-size=\"12.5\">\n";
  o << "<rect class=\"plot-bg\" x=\"" << px(f.left) << "\" y=\"" << px(f.top) << "\" width=\""
    << px(f.width) << "\" height=\"" << px(f.height) << "\" fill=\"#ffffff\"/>\n";
  // Grid and tick labels.
  o << "<g class=\"grid\" stroke=\"#e3e6ea\" stroke-width=\"1\">";
  for (double v : f.xt.values)
    o << "<path d=\"M" << px(f.sx(v)) << ' ' << px(f.top) << "V" << px(f.top + f.height) << "\"/>";
  for (double v : f.yt.values)
    o << "<path d=\"M" << px(f.left) << ' ' << px(f.sy(v)) << "H" << px(f.left + f.width) << "\"/>";
  o << "</g>\n<g class=\"ticks\" fill=\"#4a5260\">";
  for (double v : f.xt.values)
    o << "<text x=\"" << px(f.sx(v)) << "\" y=\"" << px(f.top + f.height + 18)
      << "\" text-anchor=\"middle\">" << format_fixed(v, f.xt.decimals) << "</text>";
  for (double v : f.yt.values)
    o << "<text x=\"" << px(f.left - 8) << "\" y=\"" << px(f.sy(v) + 4.2)
      << "\" text-anchor=\"end\">" << format_fixed(v, f.yt.decimals) << "</text>";
  o << "</g>\n";
  o << "<rect class=\"frame\" x=\"" << px(f.left) << "\" y=\"" << px(f.top) << "\" width=\""
    << px(f.width) << "\" height=\"" << px(f.height)
    << "\" fill=\"none\" stroke=\"#8a929e\" stroke-width=\"1\"/>\n";
  // Axis titles.
  o << "<text class=\"axis-title\" x=\"" << px(f.left + f.width / 2) << "\" y=\""
    << px(c.height - 12) << "\" text-anchor=\"middle\" font-size=\"13.5\" fill=\"#1d2330\">"
    << escape(c.x.title) << "</text>\n";
  o << "<text class=\"axis-title\" transform=\"rotate(-90)\" x=\"" << px(-(f.top + f.height / 2))
    << "\" y=\"18\""
    << " text-anchor=\"middle\" font-size=\"13.5\" fill=\"#1d2330\">" << escape(c.y.title)
    << "</text>\n";
  // Reference lines under the data.
  for (const VLine& v : c.vlines) {
    if (!finite(v.x)) continue;
    const double x = f.sx(v.x);
    o << "<g class=\"vline\"><path d=\"M" << px(x) << ' ' << px(f.top) << "V"
      << px(f.top + f.height)
      << "\" stroke=\"#1d2330\" stroke-width=\"1\" stroke-dasharray=\"2 3\"/>";
    const bool right_half = x > f.left + 0.6 * f.width;
    o << "<text x=\"" << px(right_half ? x - 6 : x + 6) << "\" y=\"" << px(f.top + 16)
      << "\" text-anchor=\"" << (right_half ? "end" : "start")
      << "\" fill=\"#1d2330\" font-size=\"12\">" << escape(v.label) << "</text></g>\n";
  }
  for (const Series* s : drawn) render_series(o, *s, f);
  // Legend.
  if (!drawn.empty()) {
    o << "<g class=\"legend\" fill=\"#1d2330\">";
    for (std::size_t i = 0; i < drawn.size(); ++i) {
      const double x = f.left + legend_pos[i].first;
      const double y = 14.0 + legend_pos[i].second * cLegendRowHeight + cLegendRowHeight / 2;
      legend_swatch(o, *legend[i], x, y);
      o << "<text x=\"" << px(x + 35) << "\" y=\"" << px(y + 4.3) << "\">"
        << escape(legend[i]->name) << "</text>";
    }
    o << "</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace rigtwin::report::svg
