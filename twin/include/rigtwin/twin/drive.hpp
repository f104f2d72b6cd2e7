#pragma once
// The series drive (issue 14 "The measured motion, not only its sine"; docs/twin.md "The
// measured motion"): the walls replay an axis' measured displacement instead of its fitted sine,
// for rigs whose motion is not a pure sine (harmonics, beats between two motors). From the
// channel's samples in the steady window:
//  1. gaps (NaN, or ticks missing) up to a tenth of the fundamental's period are filled with the
//     fitted sine plus the fit's residual interpolated linearly across the gap (exact for the
//     fundamental; a harmonic k is off by at most about (pi k g f)^2 / 2 of its amplitude at the
//     middle of a gap g); longer gaps are refused (TwinError(drive) naming the channel);
//  2. the record is put on a uniform grid at its median sampling interval, its mean removed and
//     low-pass filtered at lowpass_harmonics x f (zero phase, lowpass.hpp), so the phase of every
//     harmonic is kept and the sensor noise, which would shake the bed at the sampling rate, goes;
//  3. the replay starts a whole number of fundamental periods into the record, at least half a
//     period into the steady window (clear of the filter's edge), so twin time t and record time
//     t + k / f have the same fundamental phase and the strobe (strobe_plan) keeps using the
//     fitted phi; the mean of whole periods of the stretch (the sensor's offset) is removed;
//  4. a record shorter than the twin's vibration is repeated in whole fundamental periods, each
//     seam cross-faded over one period with a C1 weight (the record's continuation past the
//     stretch blends into its start, both at the same fundamental phase), so neither position nor
//     velocity jumps; what a repeat loses is any slower modulation (a beat longer than the stretch);
//  5. the result is multiplied by the sine drive's C1 ramp-in/ramp-out envelope (twin_envelope)
//     and sampled at max(64, 32 lowpass_harmonics) points per fundamental period (32 per period of
//     the cut-off: the piecewise-linear motion then holds the highest harmonic kept within 0.2 %,
//     as 64 per period hold the sine), the sample times as twin_motion_samples'.
#include <string>

#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

/// Gaps longer than this fraction of the fundamental period are refused.
inline constexpr double cMaxGapPeriods = 0.1;

[[nodiscard]] const char* to_string(Drive inDrive) noexcept;
/// "sine" | "series"; throws TwinError(drive) for anything else.
[[nodiscard]] Drive drive_from_string(const std::string& inText);

/// The series drive of one axis (steps 1-5 above) on [0, length_s] with ramps of `ramp_s`;
/// `fit` is the axis' fitted fundamental (A, f, phi). Throws TwinError(drive) naming the channel
/// for a trace that does not match its times, a steady window with fewer than two whole periods
/// to replay, or a gap longer than cMaxGapPeriods periods.
[[nodiscard]] TwinMotionSamples series_motion_samples(const MeasuredTrace& inTrace, const TwinAxis& inFit,
                                                      double length_s, double ramp_s, double lowpass_harmonics);

}  // namespace rigtwin::twin
