#pragma once
// The measured vibration a twin is driven with: the experiment's latest complete sensor run,
// the channels of the table that carries the container, and per axis the IEEE 1057 sine fit in
// the steady window (A, f, phi of Eq. 1 / Eq. 15). Also the raw traces, for the report.
#include <cstdint>
#include <string>
#include <vector>

#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

struct MeasuredAxis {
  char axis = 'z';
  std::string channel;           ///< e.g. "top.z"
  daq::VibrationEstimate estimate;
  std::vector<double> y_m;       ///< the channel's samples (NaN = missing)
  bool moves = false;            ///< amplitude clearly above noise: drives the twin
};

struct MeasuredVibration {
  std::int64_t run_id = 0;
  std::vector<double> t_s;       ///< db::SensorRunData::times_s(): t = 0 at tick 0
  std::vector<MeasuredAxis> axes;
  /// The axes that move, as the twin's motion.
  [[nodiscard]] std::vector<TwinAxis> twin_axes() const;
  /// The moving axes' measured displacement with their steady windows, for the series drive.
  [[nodiscard]] std::vector<MeasuredTrace> traces() const;
};

/// Throws InputError("--experiment", ...) when the experiment has no complete sensor run (and
/// says how to record one), when the run has none of the carrying table's channels (naming the
/// channels it has), or when no channel of that table vibrates.
[[nodiscard]] MeasuredVibration measured_vibration(db::Connection& db, const db::Experiment& experiment);

}  // namespace rigtwin::twin
