// The live page's status (see live_status.hpp): rolling sine fits, decimated traces, health.
#include "rigtwin/monitor/live_status.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numeric>
#include <span>

#include "rigtwin/daq/acceleration.hpp"
#include "rigtwin/daq/sine_fit.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::monitor {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::int64_t unix_ms_now() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Rounded to `decimals` for the wire: the JSON writer prints the shortest text that reads back
/// the same double, and round(x 10^d) / 10^d is the double nearest that decimal, so the value
/// costs a few characters, not seventeen.
double rounded(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::isfinite(x) ? std::round(x * scale) / scale : x;
}
/// Rounded to `digits` significant digits (uncertainties, and values without a natural scale).
double significant(double x, int digits) {
  if (!std::isfinite(x) || x == 0.0) return x;
  return rounded(x, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
}

/// One channel's rolling fit. Fitted on times relative to the window's middle, where for evenly
/// spaced samples the phase and the frequency are uncorrelated (the Jacobian's omega column
/// (t - t_c) cos is orthogonal to the phase's), then the phase is referred back to t = 0 of the
/// run's time axis, as `daq analyze` reports it: phi_0 = phi_c - 2 pi f t_c, with
/// u(phi_0)^2 = u(phi_c)^2 + (2 pi t_c u_f)^2 (first order, no covariance term by that choice).
/// Fitting on absolute times instead would make the omega column ~t_c larger than the others and
/// the normal equations ill-conditioned late in a long run.
/// An accelerometer's channel is fitted as it is and reported as the displacement of the same
/// motion (daq/acceleration.hpp: A = a / (2 pi f)^2), so the table and the live twin read it
/// like a displacement sensor. Temperature and humidity are not fitted: their window's mean.
nlohmann::json fit_channel(const daq::Channel& channel, std::span<const double> t_s, std::span<const double> y_m) {
  nlohmann::json c = {{"name", channel.name()}, {"ok", false}};
  std::size_t finite = 0;
  for (double v : y_m) finite += std::isfinite(v) ? 1U : 0U;
  c["samples"] = finite;
  if (!channel.vibrates()) {
    const daq::ChannelSummary m = daq::summarize_channel(y_m);
    const bool rh = channel.quantity == daq::Quantity::humidity;
    c["quantity"] = rh ? "humidity" : "temperature";
    if (m.samples > 0) {
      c[rh ? "mean_percent" : "mean_c"] = rounded(m.mean * (rh ? 100.0 : 1.0), 3);
      char note[96];
      std::snprintf(note, sizeof note, "%s %.2f %s (mean of the window)", rh ? "humidity" : "temperature",
                    m.mean * (rh ? 100.0 : 1.0), rh ? "% RH" : "\u00b0C");
      c["note"] = note;
    } else {
      c["note"] = "waiting for samples";
    }
    return c;
  }
  if (channel.quantity == daq::Quantity::acceleration) c["quantity"] = "acceleration";
  if (finite < 16) {
    c["note"] = "waiting for samples";
    return c;
  }
  const double t_c = 0.5 * (t_s.front() + t_s.back());
  std::vector<double> rel(t_s.size());
  for (std::size_t i = 0; i < t_s.size(); ++i) rel[i] = t_s[i] - t_c;
  try {
    const daq::SineFitResult fitted = daq::fit_sine_4param(rel, y_m);
    const bool accel = channel.quantity == daq::Quantity::acceleration;
    const daq::SineFitResult f = accel ? daq::displacement_from_acceleration(fitted) : fitted;
    if (accel) {
      c["acceleration_amplitude_m_s2"] = significant(fitted.amplitude_m, 6);
      c["acceleration_amplitude_u_m_s2"] = significant(fitted.amplitude_u_m, 3);
    }
    const double phase_0 = daq::wrap_phase(f.phase_rad - 2.0 * kPi * f.frequency_hz * t_c);
    const double phase_u = std::hypot(f.phase_u_rad, 2.0 * kPi * t_c * f.frequency_u_hz);
    // Eq. 17, Gamma = A (2 pi f)^2 / g: relative u from A and (twice) from f, independent to first order.
    const double gamma = model::vibration_intensity(f.amplitude_m, f.frequency_hz);
    const double gamma_u = f.amplitude_m > 0 && f.frequency_hz > 0
                               ? gamma * std::hypot(f.amplitude_u_m / f.amplitude_m, 2.0 * f.frequency_u_hz / f.frequency_hz)
                               : 0.0;
    c["ok"] = true;
    c["amplitude_mm"] = rounded(f.amplitude_m * 1e3, 6);
    c["amplitude_u_mm"] = significant(f.amplitude_u_m * 1e3, 3);
    c["frequency_hz"] = rounded(f.frequency_hz, 6);
    c["frequency_u_hz"] = significant(f.frequency_u_hz, 3);
    c["phase_rad"] = rounded(phase_0, 5);
    c["phase_u_rad"] = significant(std::min(phase_u, kPi), 3);  // beyond pi the phase is simply unknown
    c["offset_mm"] = rounded(f.offset_m * 1e3, 6);
    c["gamma"] = significant(gamma, 6);
    c["gamma_u"] = significant(gamma_u, 3);
    c["residual_rms_mm"] = significant(f.residual_rms_m * 1e3, 3);
    c["cycles"] = rounded(f.cycles, 2);
    c["low_confidence"] = f.low_confidence;
    c["method"] = std::string(daq::to_string(f.method));
    if (f.low_confidence) c["note"] = f.cycles < 2.0 ? "fewer than two cycles in the window" : "the fit did not converge";
  } catch (const std::exception& e) {
    c["note"] = e.what();  // nothing oscillating yet, a flat line, too few distinct times
  }
  return c;
}

/// The newest samples of one channel for drawing: per time bucket its minimum and its maximum,
/// in time order, so the envelope and every peak survive decimation. Times relative to t_end.
nlohmann::json decimate(const std::string& name, std::span<const double> t_s, std::span<const double> y_m,
                        double t_end_s, double window_s, std::size_t buckets) {
  std::vector<double> tt, yy;
  auto emit = [&](std::size_t i) {
    tt.push_back(rounded(t_s[i] - t_end_s, 5));
    yy.push_back(rounded(y_m[i] * 1e3, 5));
  };
  const std::size_t n = t_s.size();
  std::size_t first = 0;
  while (first < n && t_s[first] < t_end_s - window_s) ++first;
  if (n - first <= 2 * buckets) {
    for (std::size_t i = first; i < n; ++i) {
      if (std::isfinite(y_m[i])) emit(i);
    }
  } else {
    const double width = window_s / static_cast<double>(buckets);
    std::size_t i = first;
    for (std::size_t b = 0; b < buckets && i < n; ++b) {
      const double end = t_end_s - window_s + width * static_cast<double>(b + 1);
      std::size_t lo = n, hi = n;
      for (; i < n && (t_s[i] < end || b + 1 == buckets); ++i) {
        if (!std::isfinite(y_m[i])) continue;
        if (lo == n || y_m[i] < y_m[lo]) lo = i;
        if (hi == n || y_m[i] > y_m[hi]) hi = i;
      }
      if (lo == n) continue;  // an empty bucket (a gap) stays empty: the chart shows the gap
      emit(std::min(lo, hi));
      if (lo != hi) emit(std::max(lo, hi));
    }
  }
  return {{"name", name}, {"t_rel_s", tt}, {"y_mm", yy}};
}

}  // namespace

struct LiveStatus::Snapshot {
  std::int64_t run_id = 0;
  std::vector<daq::Channel> channels;
  std::vector<double> t_s;
  std::vector<double> values;  // row-major
  RecorderHealth health;
  nlohmann::json twin;
  LiveStatus::TwinFunction twin_function;
  std::int64_t latest_received_unix_ms = 0;
};

LiveStatus::LiveStatus(LiveStatusOptions options) : mOptions(options) {
  if (!(mOptions.fit_window_s > 0) || !(mOptions.trace_window_s > 0) || mOptions.trace_buckets == 0) {
    throw InputError("monitor", "the fit and trace windows must be > 0 s and the trace at least one bucket");
  }
  mTwin = {{"available", false}, {"note", "no twin prediction for this recording"}};
}

void LiveStatus::start_run(std::int64_t run_id, const std::vector<daq::Channel>& channels, double tick_resolution_s) {
  const std::lock_guard lock(mMutex);
  mRunId = run_id;
  mChannels = channels;
  mTickResolution_s = tick_resolution_s;
  mTicks.clear();
  mValues.clear();
  mHealth.run_id = run_id;
}

void LiveStatus::add_samples(const daq::SampleBlock& block, std::size_t rows) {
  rows = std::min(rows, block.rows());
  if (rows == 0) return;
  const std::int64_t now_ms = unix_ms_now();
  const std::lock_guard lock(mMutex);
  if (block.channels != mChannels) return;  // not this run's layout (a changed header ends the run anyway)
  const std::size_t w = mChannels.size();
  mTicks.insert(mTicks.end(), block.ticks.begin(), block.ticks.begin() + static_cast<std::ptrdiff_t>(rows));
  mValues.insert(mValues.end(), block.values_m.begin(), block.values_m.begin() + static_cast<std::ptrdiff_t>(rows * w));
  mLatestReceivedUnixMs = now_ms;
  // Keep the longer window and a quarter more (out-of-order ticks, a slightly late fit).
  const double keep_s = 1.25 * std::max(mOptions.fit_window_s, mOptions.trace_window_s);
  const auto keep_ticks = static_cast<std::int64_t>(std::ceil(keep_s / mTickResolution_s));
  const std::int64_t newest = mTicks.back();
  std::size_t drop = 0;
  while (drop < mTicks.size() && mTicks[drop] < newest - keep_ticks) ++drop;
  if (drop > 0) {
    mTicks.erase(mTicks.begin(), mTicks.begin() + static_cast<std::ptrdiff_t>(drop));
    mValues.erase(mValues.begin(), mValues.begin() + static_cast<std::ptrdiff_t>(drop * w));
  }
}

void LiveStatus::set_health(const RecorderHealth& health) {
  const std::lock_guard lock(mMutex);
  mHealth = health;
  if (mHealth.run_id == 0) mHealth.run_id = mRunId;
}

void LiveStatus::set_twin(nlohmann::json twin) {
  const std::lock_guard lock(mMutex);
  mTwin = std::move(twin);
}

void LiveStatus::set_twin_function(TwinFunction twin) {
  const std::lock_guard lock(mMutex);
  mTwinFunction = std::move(twin);
}

LiveStatus::Snapshot LiveStatus::snapshot() const {
  Snapshot s;
  const std::lock_guard lock(mMutex);
  s.run_id = mRunId;
  s.channels = mChannels;
  s.health = mHealth;
  s.twin = mTwin;
  s.twin_function = mTwinFunction;
  s.latest_received_unix_ms = mLatestReceivedUnixMs;
  const std::size_t w = mChannels.size();
  std::vector<std::size_t> order(mTicks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // A source may deliver out-of-order ticks (an `out_of_order` event); the fit wants time order.
  if (!std::is_sorted(mTicks.begin(), mTicks.end())) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mTicks[a] < mTicks[b]; });
  }
  s.t_s.reserve(order.size());
  s.values.reserve(order.size() * w);
  for (const std::size_t i : order) {
    s.t_s.push_back(static_cast<double>(mTicks[i]) * mTickResolution_s);
    for (std::size_t c = 0; c < w; ++c) s.values.push_back(mValues[i * w + c]);
  }
  return s;
}

nlohmann::json LiveStatus::compute() {
  const Snapshot s = snapshot();
  const RecorderHealth& h = s.health;
  nlohmann::json j = {{"schema", "rigtwin.monitor.status/1"},
                      {"generated_unix_ms", unix_ms_now()},
                      {"latest_sample_received_unix_ms", s.latest_received_unix_ms},
                      {"run_id", s.run_id},
                      {"state", h.state},
                      {"source", h.source},
                      {"samples_read", h.samples_read},
                      {"samples_stored", h.samples_stored},
                      {"quarantined", h.quarantined},
                      {"events", h.events},
                      {"gaps", h.gaps},
                      {"reconnects", h.reconnects},
                      {"backpressure_events", h.backpressure_events},
                      {"read_paused_s", rounded(h.read_paused_s, 3)},
                      {"queue_mib", rounded(h.queue_mib, 3)},
                      {"fit_window_s", mOptions.fit_window_s},
                      {"twin", s.twin}};
  const std::size_t w = s.channels.size();
  const std::size_t n = s.t_s.size();
  const double t_end = n > 0 ? s.t_s.back() : 0.0;
  j["stream_time_s"] = rounded(t_end, 6);
  std::size_t fit_first = 0;
  while (fit_first < n && s.t_s[fit_first] < t_end - mOptions.fit_window_s) ++fit_first;
  nlohmann::json channels = nlohmann::json::array();
  nlohmann::json traces = nlohmann::json::array();
  std::vector<double> column(n);
  for (std::size_t c = 0; c < w; ++c) {
    for (std::size_t i = 0; i < n; ++i) column[i] = s.values[i * w + c];
    const std::string name = s.channels[c].name();
    channels.push_back(fit_channel(s.channels[c], std::span<const double>(s.t_s).subspan(fit_first),
                                   std::span<const double>(column).subspan(fit_first)));
    // The page draws displacement (mm) per table; the other kinds are in the table only.
    if (s.channels[c].quantity == daq::Quantity::displacement)
      traces.push_back(decimate(name, s.t_s, column, t_end, mOptions.trace_window_s, mOptions.trace_buckets));
  }
  if (s.twin_function) {
    try {
      j["twin"] = s.twin_function(channels);
    } catch (const std::exception& e) {
      j["twin"] = {{"available", false}, {"note", std::string("the live twin failed: ") + e.what()}};
    }
  }
  j["channels"] = std::move(channels);
  j["trace"] = {{"window_s", mOptions.trace_window_s}, {"t_end_s", rounded(t_end, 6)}, {"channels", std::move(traces)}};
  return j;
}

std::string LiveStatus::json() {
  const std::lock_guard cache(mCacheMutex);
  const auto now = std::chrono::steady_clock::now();
  if (mCachedJson.empty() || now - mCachedAt >= mOptions.refresh) {
    mCachedJson = compute().dump();
    mCachedAt = now;
  }
  return mCachedJson;
}

}  // namespace rigtwin::monitor
