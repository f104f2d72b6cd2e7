#pragma once
// A small, dependency-free SVG chart writer for the HTML report: linear axes with "nice"
// 1-2-5 ticks, line series, scatter series with vertical error bars, histogram bars, a legend
// and a <title> per data point (hover text). Output is plain inline SVG: no scripts, no
// url(...) references, no xmlns link, so the report stays self-contained. Non-finite points
// are skipped, never printed.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rigtwin::report::svg {

/// Escapes text for HTML/SVG text content and double- or single-quoted attributes
/// (& < > " '); drops control characters XML forbids.
[[nodiscard]] std::string escape(std::string_view text);

/// Fixed-point formatting with `decimals` digits; "-0.0" becomes "0.0". Non-finite -> "n/a".
[[nodiscard]] std::string format_fixed(double value, int decimals);

/// Tick positions for a linear axis: step is 1, 2 or 5 times a power of ten and the ticks cover
/// [lo, hi] (values.front() <= lo, values.back() >= hi).
struct Ticks {
  double step = 1.0;
  std::vector<double> values;
  int decimals = 0;  ///< digits needed to print every tick distinctly
};

/// Nice ticks for the data range [lo, hi] with about `target_count` intervals. A degenerate or
/// non-finite range is widened to something printable.
[[nodiscard]] Ticks nice_ticks(double lo, double hi, int target_count = 6);

/// Rounds a positive raw step to the nearest (on a log scale) of 1, 2, 5 x 10^k.
[[nodiscard]] double nice_step(double raw_step);

/// Okabe & Ito (2008) colour-blind-safe palette, ordered for contrast on white (yellow last).
[[nodiscard]] const std::string& palette_colour(std::size_t index);

enum class Marker { circle, square, diamond, triangle_up, triangle_down };
[[nodiscard]] Marker palette_marker(std::size_t index);

struct Point {
  double x = 0.0;
  double y = 0.0;
  double y_err = 0.0;  ///< half-length of the vertical error bar (1 sigma); <= 0 or NaN: none
  std::string title;   ///< hover text for this point
};

enum class SeriesKind {
  scatter,  ///< markers (+ error bars), optionally joined by a thin line
  line,     ///< a polyline, optionally with hollow markers at the points
  bars,     ///< histogram: point i spans [bar_edges[i], bar_edges[i+1]] with height y
};

struct Series {
  SeriesKind kind = SeriesKind::scatter;
  std::string name;  ///< legend text
  std::string colour = "#0072B2";
  Marker marker = Marker::circle;
  std::vector<Point> points;
  std::vector<double> bar_edges;  ///< bars only: points.size() + 1 edges
  bool connect = false;           ///< scatter: join points in order with a thin line
  bool markers = true;            ///< line: draw hollow markers (carrying the titles)
  bool dashed = false;            ///< line / connecting line dashed
  /// line: y_err drawn as a shaded band y +- y_err around the line (an uncertainty band)
  /// instead of error bars.
  bool band = false;
  double marker_size = 4.5;       ///< radius (px)
  std::string line_title;         ///< hover text of the whole line (e.g. a fitted model)
  int legend_rank = 0;            ///< legend order (stable sort), independent of drawing order
};

struct Axis {
  std::string title;  ///< with units, e.g. "Frequency f (Hz)"
  bool include_zero = false;
  std::optional<double> min;  ///< fixed range instead of the data's
  std::optional<double> max;
};

/// A labelled vertical reference line (e.g. "same Gamma").
struct VLine {
  double x = 0.0;
  std::string label;
};

struct Chart {
  std::string aria_label;  ///< what the chart shows, for screen readers
  Axis x;
  Axis y;
  double width = 880.0;
  double height = 420.0;
  std::vector<Series> series;
  std::vector<VLine> vlines;
};

/// Number of finite points a series would draw.
[[nodiscard]] std::size_t drawable_points(const Series& series);

/// Renders one <svg viewBox=...> element. Each drawn series is one <g class="series"> holding
/// only its marks (paths / circles); series without finite points are left out, legend too.
[[nodiscard]] std::string render_chart(const Chart& chart);

}  // namespace rigtwin::report::svg
