#pragma once
// Monte Carlo spread of the four-parameter fit against the Cramer-Rao bound, shared by the
// default test (200 seeds) and the long-labelled one (cramer_rao_long_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "rigtwin/daq/cramer_rao.hpp"
#include "rigtwin/daq/sine_fit.hpp"
#include "synthetic_signal.hpp"

namespace rigtwin::daq::test {

struct CrbCase {
  SineTruth truth;
  double fs_hz;
  std::size_t samples;
  double sigma;
};

struct Ratios {
  double amplitude, frequency, phase;
};

inline double sample_std(const std::vector<double>& v, double centre) {
  double s2 = 0.0;
  for (double x : v) s2 += (x - centre) * (x - centre);
  return std::sqrt(s2 / static_cast<double>(v.size() - 1));
}

inline double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

inline Ratios monte_carlo(const CrbCase& c, int seeds) {
  std::vector<double> a, f, p;
  const double duration = static_cast<double>(c.samples) / c.fs_hz;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto rec = make_record(c.truth, c.fs_hz, duration, c.sigma, static_cast<unsigned>(seed));
    const SineFitResult r = fit_sine_4param(rec.t, rec.y);
    EXPECT_TRUE(r.converged) << "seed " << seed;
    a.push_back(r.amplitude_m);
    f.push_back(r.frequency_hz);
    p.push_back(c.truth.phase_rad + phase_diff(r.phase_rad, c.truth.phase_rad));
  }
  const SineCramerRaoBound b = sine_cramer_rao_bound(c.samples, c.fs_hz, c.truth.amplitude, c.sigma);
  // Unbiased to well inside the spread: the mean of `seeds` estimates is within 4 std / sqrt(n).
  const double k = 4.0 / std::sqrt(static_cast<double>(seeds));
  EXPECT_NEAR(mean(a), c.truth.amplitude, k * b.amplitude_std * 1.5);
  EXPECT_NEAR(mean(f), c.truth.frequency_hz, k * b.frequency_std_hz * 1.5);
  EXPECT_NEAR(mean(p), c.truth.phase_rad, k * b.phase_std_rad * 1.5);
  return {sample_std(a, mean(a)) / b.amplitude_std, sample_std(f, mean(f)) / b.frequency_std_hz,
          sample_std(p, mean(p)) / b.phase_std_rad};
}

inline void check_ratios(const Ratios& r, const std::string& label) {
  std::cout << "[ CRB ] " << label << ": std/CRB  A " << r.amplitude << "  f " << r.frequency
            << "  phi " << r.phase << '\n';
  for (double x : {r.amplitude, r.frequency, r.phase}) {
    EXPECT_LT(x, 1.5) << label;
    EXPECT_GT(x, 0.8) << label;
  }
}

}  // namespace rigtwin::daq::test
