// The measured vibration of the carrying table (see vibration.hpp).
#include "rigtwin/twin/vibration.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "rigtwin/daq/acceleration.hpp"
#include "rigtwin/model/channel_name.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/twin/error.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::twin {

namespace {

/// How many standard uncertainties a fitted amplitude must reach before the axis counts as
/// moving. The fit takes the highest of about n/2 independent periodogram peaks, so on a channel
/// of pure noise the best "sine" is the largest of n/2 Rayleigh-distributed amplitudes, typically
/// 3-5 u (a fixed 3 u let noise drive the twin). Asking that n/2 noise peaks all stay below the
/// threshold with probability 1 - 1e-3 gives A/u > sqrt(2 ln(n / 2 / 1e-3)) (the false-alarm
/// level of the Lomb-Scargle periodogram: Scargle, ApJ 263, 835 (1982), Eq. 14; Horne &
/// Baliunas, ApJ 302, 757 (1986)); 5.3 u for the 3000 samples of 1.5 s at 2 kHz.
double detection_threshold(std::size_t samples) {
  constexpr double cFalseAlarm = 1e-3;
  const double independent = std::max(1.0, 0.5 * static_cast<double>(samples));
  return std::sqrt(2.0 * std::log(independent / cFalseAlarm));
}

}  // namespace

std::vector<TwinAxis> MeasuredVibration::twin_axes() const {
  std::vector<TwinAxis> out;
  for (const MeasuredAxis& a : axes) {
    if (!a.moves) continue;
    const auto& f = a.estimate.fit;
    out.push_back({a.axis, f.amplitude_m, f.frequency_hz, f.phase_rad});
  }
  return out;
}

std::vector<MeasuredTrace> MeasuredVibration::traces() const {
  std::vector<MeasuredTrace> out;
  for (const MeasuredAxis& a : axes) {
    if (!a.moves) continue;
    out.push_back({a.axis, a.channel, t_s, a.y_m, a.estimate.window.start_s, a.estimate.window.end_s});
  }
  return out;
}

MeasuredVibration measured_vibration(db::Connection& conn, const db::Experiment& e) {
  std::optional<std::int64_t> run_id;
  for (const auto& s : db::list_sensor_runs(conn)) {
    if (s.experiment_id == e.id && s.status == db::RunStatus::complete) run_id = s.run_id;  // the latest
  }
  const std::string table(model::to_string(e.table));
  if (!run_id) {
    throw TwinError(Subject::experiment, fmt::format("experiment {} has no complete sensor run; record the {} table's "
                                                 "vibration first: rigtwin daq record --db FILE --experiment {} "
                                                 "--source serial:/dev/ttyUSB0?baud=115200 (or virtual:?channels={}.x,{}.z...)",
                                                 e.id, table, e.id, table, table));
  }
  const db::SensorRunData run = db::load_sensor_run(conn, *run_id);
  MeasuredVibration mv;
  mv.run_id = *run_id;
  const std::size_t nc = run.info.channels.size();
  if (run.ticks.empty()) throw TwinError(Subject::experiment, fmt::format("sensor run {} holds no samples", *run_id));
  mv.t_s = run.times_s();
  // One channel of the carrying table fitted as an axis's motion. An accelerometer's fit is
  // turned into the displacement of the same motion (daq/acceleration.hpp) and its samples, bias
  // removed and scaled by -1 / (2 pi f)^2, into that axis's trace.
  const auto add_axis = [&](std::size_t c, char axis, bool accelerometer) {
    MeasuredAxis a;
    a.channel = run.info.channels[c];
    a.axis = axis;
    a.y_m = run.channel_values_m(c);
    try {
      a.estimate = daq::estimate_vibration(mv.t_s, a.y_m);
      if (accelerometer) {
        const daq::SineFitResult acc = a.estimate.fit;
        a.estimate.fit = daq::displacement_from_acceleration(acc);
        const double w = 2.0 * model::kPi * acc.frequency_hz;
        for (double& v : a.y_m) v = w > 0.0 ? -(v - acc.offset_m) / (w * w) : v;
      }
      const auto& f = a.estimate.fit;
      a.moves = f.converged && f.frequency_hz > 0.0 && f.amplitude_m > 1e-6 &&
                f.amplitude_m > detection_threshold(f.samples_used) * f.amplitude_u_m;
    } catch (const InputError& err) {
      spdlog::warn("sensor run {} channel {}: {}", *run_id, a.channel, err.what());
      return;
    }
    mv.axes.push_back(std::move(a));
  };
  std::string have;
  for (std::size_t c = 0; c < nc; ++c) {
    have += (c ? "," : "") + run.info.channels[c];
    const auto ch = model::parse_channel_name(run.info.channels[c]);
    if (ch && ch->first == e.table) add_axis(c, model::to_string(ch->second).front(), false);
  }
  // An accelerometer of the carrying table drives an axis no displacement sensor measured (issue 18).
  for (std::size_t c = 0; c < nc; ++c) {
    const auto k = model::parse_channel_kind(run.info.channels[c]);
    if (!k || k->quantity != model::Quantity::acceleration || k->table != e.table) continue;
    const char axis = model::to_string(k->axis).front();
    if (std::none_of(mv.axes.begin(), mv.axes.end(), [&](const MeasuredAxis& m) { return m.axis == axis; }))
      add_axis(c, axis, true);
  }
  if (mv.axes.empty()) {
    throw TwinError(Subject::experiment, fmt::format("sensor run {} of experiment {} has channels {} but none of the "
                                                 "carrying table '{}' ({}.x, {}.y, {}.z) that can be analysed; "
                                                 "record that table, or correct the experiment's --table",
                                                 *run_id, e.id, have, table, table, table, table));
  }
  if (mv.twin_axes().empty()) {
    throw TwinError(Subject::experiment, fmt::format("sensor run {}: no channel of the '{}' table vibrates (amplitudes "
                                                 "at the noise level); nothing to drive the twin with",
                                                 *run_id, table));
  }
  return mv;
}

}  // namespace rigtwin::twin
