#pragma once
// The report's figures, built from ReportData with the SVG chart writer: packing density vs
// frequency per amplitude (seed paper Fig. 7/8), vs vibration intensity Gamma (Fig. 9, Eq. 17),
// displacement traces with their fitted sine (Eq. 1), and the PSD histogram against its model.
// Each returns the SVG and a caption; std::nullopt when there is nothing to draw.
#include <optional>
#include <string>

#include "rigtwin/report/data.hpp"

namespace rigtwin::report {

struct Figure {
  std::string svg;
  std::string caption_html;  ///< already escaped
};

[[nodiscard]] std::optional<Figure> density_frequency_figure(const DensitySweep& sweep);
[[nodiscard]] std::optional<Figure> density_gamma_figure(const DensitySweep& sweep);
[[nodiscard]] std::optional<Figure> trace_figure(const DisplacementTrace& trace);
[[nodiscard]] std::optional<Figure> psd_figure(const PsdComparison& psd);

/// The densest (amplitude, frequency) of a sweep, from experiments or from twin runs.
struct BestPoint {
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double density = 0.0;
  double density_uncertainty = 0.0;
  std::string label;
};
[[nodiscard]] std::optional<BestPoint> best_experiment(const DensitySweep& sweep);
[[nodiscard]] std::optional<BestPoint> best_simulation(const DensitySweep& sweep);

/// Largest density spread at one common Gamma between two amplitudes' curves (Fig. 9 point:
/// Gamma alone does not fix the density); curves are interpolated linearly in Gamma.
struct GammaSpread {
  double gamma = 0.0;
  double amplitude_low_m = 0.0;  ///< the amplitude with the lower density there
  double density_low = 0.0;
  double amplitude_high_m = 0.0;
  double density_high = 0.0;
};
[[nodiscard]] std::optional<GammaSpread> largest_gamma_spread(const DensitySweep& sweep);

/// "0.50 mm" style helpers shared with the tables.
[[nodiscard]] std::string format_mm(double metres, int decimals = 2);

}  // namespace rigtwin::report
