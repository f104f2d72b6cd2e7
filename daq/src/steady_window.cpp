#include "rigtwin/daq/steady_window.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rigtwin/daq/spectrum.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Block {
  std::size_t begin = 0, end = 0;  // index range into the input
  double envelope = kNaN;
  double frequency_hz = kNaN;
};

double quantile(std::vector<double>& v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(std::llround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  return quantile(v, 0.5);
}

/// Envelope and local frequency of one block (finite samples only).
void measure_block(std::span<const double> t_s, std::span<const double> y, Block& b) {
  std::vector<double> t, v;
  for (std::size_t i = b.begin; i < b.end; ++i) {
    if (std::isfinite(t_s[i]) && std::isfinite(y[i])) {
      t.push_back(t_s[i]);
      v.push_back(y[i]);
    }
  }
  // A block mostly lost to a dropout says nothing either way (left unknown, not unsteady).
  if (v.size() < 8 || 4 * v.size() < 3 * (b.end - b.begin)) return;
  std::vector<double> work = v;
  const double q05 = quantile(work, 0.05);
  const double q95 = quantile(work, 0.95);
  const double mid = quantile(work, 0.5);
  b.envelope = (q95 - q05) / (2.0 * std::sin(0.45 * model::kPi));
  if (!(b.envelope > 0.0)) return;
  // 3-point median, then upward crossings of the block median with hysteresis +-h: a crossing
  // counts when the signal goes from below -h to above +h; its time is interpolated at 0.
  const double h = 0.3 * b.envelope;
  const std::size_t n = v.size();
  std::vector<double> m(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || i + 1 == n) {
      m[i] = v[i] - mid;
    } else {
      m[i] = std::max(std::min(v[i - 1], v[i]), std::min(std::max(v[i - 1], v[i]), v[i + 1])) - mid;
    }
  }
  bool armed = false;  // seen below -h since the last crossing
  double last_zero_t = kNaN;
  double first = kNaN, last = kNaN;
  int crossings = 0;
  for (std::size_t i = 1; i < m.size(); ++i) {
    if (m[i] < -h) armed = true;
    if (m[i - 1] < 0.0 && m[i] >= 0.0) {
      last_zero_t = t[i - 1] + (t[i] - t[i - 1]) * (-m[i - 1]) / (m[i] - m[i - 1]);
    }
    if (armed && m[i] > h && std::isfinite(last_zero_t)) {
      if (crossings == 0) first = last_zero_t;
      last = last_zero_t;
      ++crossings;
      armed = false;
    }
  }
  if (crossings >= 3 && last > first) b.frequency_hz = (crossings - 1) / (last - first);
}

}  // namespace

SteadyWindow find_steady_window(std::span<const double> t_s, std::span<const double> y,
                                double frequency_hz, const SteadyWindowOptions& options) {
  const UniformSeries series = make_uniform(t_s, y);  // validates the input
  if (!(frequency_hz > 0.0)) frequency_hz = estimate_spectral_peak(series).frequency_hz;

  SteadyWindow w;
  std::size_t first = 0, last = t_s.size();
  while (first < last && !(std::isfinite(t_s[first]) && std::isfinite(y[first]))) ++first;
  while (last > first && !(std::isfinite(t_s[last - 1]) && std::isfinite(y[last - 1]))) --last;
  w.begin = first;
  w.end = last;
  w.start_s = t_s[first];
  w.end_s = t_s[last - 1];
  w.plateau_frequency_hz = frequency_hz;
  w.block_s = options.block_cycles / frequency_hz;

  // Blocks by time, so gaps and non-uniform sampling need no special case.
  std::vector<Block> blocks;
  {
    const double t0 = t_s[first];
    Block cur{first, first};
    double cur_end = t0 + w.block_s;
    for (std::size_t i = first; i < last; ++i) {
      if (!std::isfinite(t_s[i])) continue;
      while (t_s[i] >= cur_end) {
        cur.end = i;
        blocks.push_back(cur);
        cur = Block{i, i};
        cur_end += w.block_s;
      }
    }
    cur.end = last;
    blocks.push_back(cur);
  }
  for (Block& b : blocks) measure_block(t_s, y, b);
  w.blocks = blocks.size();

  std::vector<double> env;
  for (const Block& b : blocks) {
    if (std::isfinite(b.envelope)) env.push_back(b.envelope);
  }
  if (env.empty()) {
    w.reason = "no block holds enough finite samples";
    return w;
  }
  std::vector<double> work = env;
  const double p95 = quantile(work, 0.95);
  std::vector<double> high;
  for (double e : env) {
    if (e >= 0.5 * p95) high.push_back(e);
  }
  const double level = median(high);
  std::vector<double> freqs;
  for (const Block& b : blocks) {
    if (std::abs(b.envelope - level) <= options.amplitude_tolerance * level &&
        std::isfinite(b.frequency_hz)) {
      freqs.push_back(b.frequency_hz);
    }
  }
  const double f_plateau = freqs.empty() ? frequency_hz : median(freqs);
  // 1 steady, 0 not, -1 unknown (a dropout left too few samples): a run goes on through
  // unknown blocks, so a short sensor dropout does not split the plateau.
  auto state = [&](const Block& b) {
    if (!std::isfinite(b.envelope)) return -1;
    return std::abs(b.envelope - level) <= options.amplitude_tolerance * level &&
                   std::isfinite(b.frequency_hz) &&
                   std::abs(b.frequency_hz - f_plateau) <= options.frequency_tolerance * f_plateau
               ? 1
               : 0;
  };
  std::size_t best_begin = 0, best_len = 0;
  for (std::size_t i = 0; i < blocks.size();) {
    if (state(blocks[i]) != 1) {
      ++i;
      continue;
    }
    std::size_t j = i, last_steady = i;
    for (; j < blocks.size(); ++j) {
      const int s = state(blocks[j]);
      if (s == 0) break;
      if (s == 1) last_steady = j;
    }
    if (last_steady + 1 - i > best_len) {
      best_len = last_steady + 1 - i;
      best_begin = i;
    }
    i = j;
  }
  w.plateau_frequency_hz = f_plateau;
  w.plateau_amplitude = level;
  const double cycles = static_cast<double>(best_len) * options.block_cycles;
  if (best_len == 0 || cycles < options.min_cycles) {
    w.reason = "longest steady run holds " + std::to_string(cycles) + " cycles, fewer than " +
               std::to_string(options.min_cycles);
    return w;
  }
  std::vector<double> run_env;
  for (std::size_t i = best_begin; i < best_begin + best_len; ++i) {
    if (std::isfinite(blocks[i].envelope)) run_env.push_back(blocks[i].envelope);
  }
  w.plateau_amplitude = median(run_env);
  w.found = true;
  w.steady_blocks = best_len;
  w.begin = blocks[best_begin].begin;
  w.end = blocks[best_begin + best_len - 1].end;
  while (w.begin < w.end && !std::isfinite(t_s[w.begin])) ++w.begin;
  while (w.end > w.begin && !std::isfinite(t_s[w.end - 1])) --w.end;
  w.start_s = t_s[w.begin];
  w.end_s = t_s[w.end - 1];
  return w;
}

}  // namespace rigtwin::daq
