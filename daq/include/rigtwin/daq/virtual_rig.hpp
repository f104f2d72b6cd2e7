#pragma once
// The virtual rig: what the displacement sensors of the seed paper's three-table rig would read,
// built on model/. Each axis has its own vibration motor; its inverter frequency sets the motor
// speed through Eq. 2 (with slip), one excitation per revolution, so f = n (rev/s). Amplitudes
// come from an eccentric calibration at a setting or are given; each table/axis reads
//   S(t) = offset + drift t + e(t) A [sin(Phi(t) + phi) + h2 sin(2 (Phi(t) + phi) + phi2)] + noise,
// quantised to the resolution (h2: an optional 2nd harmonic, relative to A, as a table that
// rocks or an eccentric drive that is not quite harmonic would show; default 0, a pure sine),
// Phi(t) = 2 pi integral f(t) dt. During the start-up and run-down ramps the inverter frequency
// ramps linearly and the envelope e = (f(t)/f)^2 follows the exciter force m e omega^2 (a table
// below its suspension resonance moves as F/k); in the steady part e = 1.
// Channels of the other kinds (issue 18): an accelerometer on a table and axis reads the second
// derivative of the sine terms at the instantaneous frequency, -e A w(t)^2 [sin + 4 h2 sin(2 ...)]
// + its own noise (no offset, drift or quantisation: accelerometers are AC-coupled); a table's
// temperature and humidity vary slowly about temperature_c and humidity.
// Deterministic for a seed (mt19937_64 and our own Box-Muller, not the library's distributions,
// whose output differs between standard libraries). Dropouts blank one channel (NaN) for a while.
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/sample.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/daq/uri.hpp"
#include "rigtwin/model/eccentric.hpp"
#include "rigtwin/model/motor.hpp"

namespace rigtwin::daq {

struct VirtualRigConfig {
  std::vector<Channel> channels;                    ///< default: the nine displacement channels
  model::MotorModel motor{};                        ///< Eq. 2, shared by the three axis motors
  std::array<double, 3> inverter_frequency_hz{30.0, 30.0, 30.0};  ///< per axis x, y, z
  /// amplitude_m[table][axis] (m), used unless `eccentric` is set
  std::array<std::array<double, 3>, 3> amplitude_m{{{5e-4, 5e-4, 5e-4}, {5e-4, 5e-4, 5e-4}, {5e-4, 5e-4, 5e-4}}};
  std::optional<model::EccentricCalibration> eccentric;  ///< amplitudes from the calibration ...
  double eccentric_setting = 0.0;                         ///< ... at this setting (all tables)
  std::array<double, 3> phase_rad{0.0, 0.0, 0.0};  ///< phi per axis, at t = 0 without ramps
  double harmonic2 = 0.0;          ///< h2: 2nd harmonic amplitude relative to A (all axes)
  double harmonic2_phase_rad = 0.0;  ///< phi2: its phase relative to twice the fundamental's
  double noise_m = 1e-6;           ///< Gaussian sensor noise, standard deviation (m)
  double accel_noise_m_s2 = 0.02;  ///< an accelerometer's noise, standard deviation (m/s^2)
  double temperature_c = 22.0;     ///< air temperature about which a temperature channel varies
  double humidity = 0.45;          ///< relative humidity (fraction) about which a humidity channel varies
  double resolution_m = 1e-7;      ///< quantisation step (m); 0 = none
  double offset_m = 0.0;           ///< sensor zero offset (m)
  double drift_m_s = 0.0;          ///< linear drift (m/s)
  double dropout_rate_hz = 0.0;    ///< mean rate of sensor dropouts (Poisson)
  double dropout_s = 0.005;        ///< length of one dropout (s)
  double ramp_up_s = 0.0;          ///< start-up ramp (s), inside duration_s
  double ramp_down_s = 0.0;        ///< run-down ramp (s), inside duration_s
  double sample_rate_hz = 5000.0;
  double duration_s = 2.0;         ///< total, ramps included
  std::uint64_t seed = 1;
  double tick_resolution_s = kDefaultTickResolution_s;
};

/// virtual:?table=top&fx=30&ax_mm=0.5&noise_mm=0.001&rate_hz=5000&duration_s=2&seed=1 ...
/// (docs/daq-format.md lists the keys). Throws rigtwin::InputError naming the key.
[[nodiscard]] VirtualRigConfig virtual_rig_config_from_uri(const SourceUri& inUri);

class VirtualRig {
 public:
  /// Throws rigtwin::InputError for an inconsistent configuration.
  explicit VirtualRig(VirtualRigConfig inConfig);

  /// Appends the next up to `inMaxRows` samples (and dropout events); false once all are out.
  bool generate(std::size_t inMaxRows, ReadBatch& out);
  [[nodiscard]] std::int64_t total_samples() const noexcept { return mTotal; }
  [[nodiscard]] std::int64_t next_sample() const noexcept { return mNext; }
  [[nodiscard]] std::int64_t tick_of(std::int64_t inSample) const noexcept;

  /// Steady-state truth, for tests and the log's metadata.
  [[nodiscard]] double frequency_hz(model::Axis inAxis) const noexcept;  ///< Eq. 2
  [[nodiscard]] double amplitude_m(model::Table inTable, model::Axis inAxis) const noexcept;
  /// phi of S = A sin(2 pi f t + phi) in the steady part (the start-up ramp shifts it), in (-pi, pi].
  [[nodiscard]] double steady_phase_rad(model::Axis inAxis) const noexcept;
  [[nodiscard]] LogMetadata metadata() const;
  [[nodiscard]] const VirtualRigConfig& config() const noexcept { return mConfig; }

 private:
  [[nodiscard]] double phase_integral_rad(int inAxis, double inT_s) const noexcept;  // Phi(t)
  [[nodiscard]] double envelope(double inT_s) const noexcept;
  [[nodiscard]] double frequency_factor(double inT_s) const noexcept;  ///< f(t) / f, 0..1 in the ramps
  [[nodiscard]] double gaussian() noexcept;

  VirtualRigConfig mConfig;
  std::array<double, 3> mFrequency_hz{};
  std::array<std::array<double, 3>, 3> mAmplitude_m{};
  std::int64_t mTotal = 0;
  std::int64_t mNext = 0;
  std::mt19937_64 mNoise;
  std::mt19937_64 mDropouts;  // separate stream: dropouts do not change the noise
  std::vector<std::int64_t> mDropoutUntil;  // per channel: sample index where its dropout ends
};

/// virtual:... as a SampleSource; speed=max (default) or a real-time factor.
class VirtualSource final : public SampleSource {
 public:
  explicit VirtualSource(SourceUri inUri);
  void start() override;
  ReadBatch read(std::chrono::milliseconds timeout) override;
  void stop() override { mStopped = true; }
  [[nodiscard]] std::vector<Channel> channels() const override { return mRig.config().channels; }
  [[nodiscard]] double tick_resolution_s() const override { return mRig.config().tick_resolution_s; }
  [[nodiscard]] LogMetadata metadata() const override { return mRig.metadata(); }
  [[nodiscard]] std::string uri() const override { return mUri.text; }
  [[nodiscard]] const VirtualRig& rig() const noexcept { return mRig; }

 private:
  SourceUri mUri;
  VirtualRig mRig;
  std::optional<double> mSpeed;
  std::size_t mBlockRows = 4096;
  std::chrono::steady_clock::time_point mWallStart{};
  bool mPacing = false;
  bool mStopped = false;
};

}  // namespace rigtwin::daq
