#pragma once
// "When the vibration stabilised": the part of a record between the motors' start-up and
// run-down ramps, found from the signal itself.
//
// The record is cut into blocks of `block_cycles` periods of the dominant frequency (from the
// interpolated FFT). Per block, an amplitude envelope robust to a few outliers,
//   A_block = (q95 - q05) / (2 sin(0.45 pi))   (quantiles of a sine's arcsine distribution),
// and a local frequency from hysteresis mean-crossings of a 3-point median (so single spikes do
// not count as crossings). The plateau level is the median envelope of the blocks above half the
// 95th-percentile envelope; a block is steady when its envelope is within `amplitude_tolerance`
// and its frequency within `frequency_tolerance` of the plateau's. The window is the longest run
// of steady blocks; if it holds fewer than `min_cycles` periods, the whole record is returned
// with found = false.
#include <cstddef>
#include <span>
#include <string>

namespace rigtwin::daq {

struct SteadyWindowOptions {
  double block_cycles = 4.0;           ///< block length, in periods of the dominant frequency
  double amplitude_tolerance = 0.08;   ///< relative to the plateau envelope
  double frequency_tolerance = 0.02;   ///< relative to the plateau frequency
  double min_cycles = 10.0;            ///< shortest acceptable window, in periods
};

struct SteadyWindow {
  bool found = false;         ///< false: no steady run long enough; the whole record is given
  double start_s = 0.0;       ///< first sample time in the window
  double end_s = 0.0;         ///< last sample time in the window
  std::size_t begin = 0;      ///< index range [begin, end) into the input arrays
  std::size_t end = 0;
  double plateau_amplitude = 0.0;     ///< median block envelope in the window (units of y)
  double plateau_frequency_hz = 0.0;  ///< median block frequency in the window
  double block_s = 0.0;               ///< block length used
  std::size_t blocks = 0;             ///< blocks in the record
  std::size_t steady_blocks = 0;      ///< blocks in the window
  std::string reason;                 ///< why found is false
};

/// @param frequency_hz the dominant frequency (<= 0: estimated here by the interpolated FFT)
/// Throws rigtwin::InputError as make_uniform() (spectrum.hpp) for unusable input.
[[nodiscard]] SteadyWindow find_steady_window(std::span<const double> t_s, std::span<const double> y,
                                              double frequency_hz = 0.0,
                                              const SteadyWindowOptions& options = {});

}  // namespace rigtwin::daq
