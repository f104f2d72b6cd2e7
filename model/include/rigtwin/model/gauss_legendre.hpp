#pragma once
// Gauss-Legendre quadrature on [-1, 1]: nodes and weights of order N, computed once per order by
// Newton iteration on the Legendre polynomial P_N from the usual cosine guess (Abramowitz &
// Stegun 25.4.29); converges to machine precision in a few steps. Used for the PSD moments
// (model/psd_stats.cpp) and the sphere-cylinder intersection volumes (sim/measure.cpp).
#include <array>
#include <cmath>
#include <cstddef>

namespace rigtwin::model {

template <std::size_t N>
struct GaussLegendreRule {
  std::array<double, N> node{};
  std::array<double, N> weight{};
};

template <std::size_t N>
[[nodiscard]] const GaussLegendreRule<N>& gauss_legendre() {
  static const GaussLegendreRule<N> rule = [] {
    GaussLegendreRule<N> r;
    constexpr int n = static_cast<int>(N);
    for (int i = 0; i < n; ++i) {
      double x = std::cos(3.14159265358979323846 * (i + 0.75) / (n + 0.5));
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0;
        double p1 = x;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      r.node[static_cast<std::size_t>(i)] = x;
      r.weight[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    return r;
  }();
  return rule;
}

}  // namespace rigtwin::model
