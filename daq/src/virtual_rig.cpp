// The virtual rig's signal model (see virtual_rig.hpp).
#include "rigtwin/daq/virtual_rig.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

constexpr double cTwoPi = 2.0 * model::kPi;

void require(bool ok, const char* where, const std::string& message) {
  if (!ok) throw InputError(where, message);
}

double wrap_pi(double phase) {
  double p = std::fmod(phase, cTwoPi);
  if (p > model::kPi) p -= cTwoPi;
  if (p <= -model::kPi) p += cTwoPi;
  return p;
}

}  // namespace

VirtualRig::VirtualRig(VirtualRigConfig inConfig)
    : mConfig(std::move(inConfig)), mNoise(mConfig.seed), mDropouts(mConfig.seed ^ 0x9E3779B97F4A7C15ULL) {
  auto& c = mConfig;
  if (c.channels.empty()) {
    const auto all = all_channels();
    c.channels.assign(all.begin(), all.end());
  }
  require(std::isfinite(c.sample_rate_hz) && c.sample_rate_hz > 0, "rate_hz", fmt::format("must be > 0, got {}", c.sample_rate_hz));
  require(c.sample_rate_hz * c.tick_resolution_s <= 1.0, "rate_hz",
          fmt::format("{} Hz is faster than the tick resolution {} s", c.sample_rate_hz, c.tick_resolution_s));
  require(std::isfinite(c.duration_s) && c.duration_s > 0, "duration_s", fmt::format("must be > 0, got {}", c.duration_s));
  require(c.ramp_up_s >= 0 && c.ramp_down_s >= 0 && c.ramp_up_s + c.ramp_down_s <= c.duration_s, "ramp_up_s",
          fmt::format("ramps ({} s up, {} s down) must be >= 0 and fit in duration_s = {} s", c.ramp_up_s, c.ramp_down_s,
                      c.duration_s));
  require(c.noise_m >= 0 && std::isfinite(c.noise_m), "noise_mm", "must be >= 0");
  require(c.accel_noise_m_s2 >= 0 && std::isfinite(c.accel_noise_m_s2), "accel_noise_m_s2", "must be >= 0");
  require(std::isfinite(c.temperature_c) && c.temperature_c > -273.15, "temperature_c", "must be above absolute zero");
  require(c.humidity >= 0 && c.humidity <= 1, "humidity_percent", "must be within 0..100");
  require(c.harmonic2 >= 0 && std::isfinite(c.harmonic2), "h2", fmt::format("must be >= 0, got {}", c.harmonic2));
  require(std::isfinite(c.harmonic2_phase_rad), "h2_phase_rad", "must be finite");
  require(c.resolution_m >= 0 && std::isfinite(c.resolution_m), "resolution_mm", "must be >= 0");
  require(c.dropout_rate_hz >= 0 && c.dropout_s > 0, "dropout_hz", "need dropout_hz >= 0 and dropout_ms > 0");
  for (int a = 0; a < 3; ++a) {
    require(c.inverter_frequency_hz[static_cast<std::size_t>(a)] >= 0, "fx", "inverter frequencies must be >= 0");
    mFrequency_hz[static_cast<std::size_t>(a)] =
        c.motor.excitation_frequency_hz(c.inverter_frequency_hz[static_cast<std::size_t>(a)]);  // Eq. 2
  }
  for (std::size_t t = 0; t < 3; ++t) {
    for (std::size_t a = 0; a < 3; ++a) {
      mAmplitude_m[t][a] = c.eccentric ? c.eccentric->amplitude_m(c.eccentric_setting, static_cast<model::Axis>(a))
                                       : c.amplitude_m[t][a];
      require(mAmplitude_m[t][a] >= 0 && std::isfinite(mAmplitude_m[t][a]), "ax_mm", "amplitudes must be >= 0");
    }
  }
  mTotal = static_cast<std::int64_t>(std::floor(c.duration_s * c.sample_rate_hz + 1e-9));
  mDropoutUntil.assign(c.channels.size(), -1);
}

std::int64_t VirtualRig::tick_of(std::int64_t inSample) const noexcept {
  // From the sample index, never accumulated: no clock drift however long the run.
  return std::llround(static_cast<double>(inSample) / (mConfig.sample_rate_hz * mConfig.tick_resolution_s));
}

double VirtualRig::frequency_hz(model::Axis inAxis) const noexcept {
  return mFrequency_hz[static_cast<std::size_t>(inAxis)];
}

double VirtualRig::amplitude_m(model::Table inTable, model::Axis inAxis) const noexcept {
  return mAmplitude_m[static_cast<std::size_t>(inTable)][static_cast<std::size_t>(inAxis)];
}

double VirtualRig::steady_phase_rad(model::Axis inAxis) const noexcept {
  // Phi(t) = 2 pi f (t - T_up / 2) after the start-up ramp.
  const auto a = static_cast<std::size_t>(inAxis);
  return wrap_pi(mConfig.phase_rad[a] - model::kPi * mFrequency_hz[a] * mConfig.ramp_up_s);
}

double VirtualRig::phase_integral_rad(int inAxis, double inT_s) const noexcept {
  const double up = mConfig.ramp_up_s;
  const double down = mConfig.ramp_down_s;
  const double down_start = mConfig.duration_s - down;
  double integral = 0.0;  // integral of f(t)/f from 0 to t
  if (up > 0 && inT_s < up) {
    integral = inT_s * inT_s / (2.0 * up);
  } else {
    integral = up / 2.0 + (std::min(inT_s, down_start) - up);
    if (down > 0 && inT_s > down_start) {
      const double u = std::min(inT_s, mConfig.duration_s) - down_start;
      integral += u - u * u / (2.0 * down);
    }
  }
  return cTwoPi * mFrequency_hz[static_cast<std::size_t>(inAxis)] * integral;
}

double VirtualRig::frequency_factor(double inT_s) const noexcept {
  // d/dt of phase_integral_rad / (2 pi f): the instantaneous frequency's share of f.
  const double up = mConfig.ramp_up_s;
  const double down = mConfig.ramp_down_s;
  const double down_start = mConfig.duration_s - down;
  if (up > 0 && inT_s < up) return inT_s / up;
  if (down > 0 && inT_s > down_start) return std::max(0.0, 1.0 - (inT_s - down_start) / down);
  return 1.0;
}

double VirtualRig::envelope(double inT_s) const noexcept {
  double r = 1.0;
  if (mConfig.ramp_up_s > 0 && inT_s < mConfig.ramp_up_s) r = inT_s / mConfig.ramp_up_s;
  const double down_start = mConfig.duration_s - mConfig.ramp_down_s;
  if (mConfig.ramp_down_s > 0 && inT_s > down_start) r = std::max(0.0, (mConfig.duration_s - inT_s) / mConfig.ramp_down_s);
  return r * r;  // exciter force ~ omega^2
}

double VirtualRig::gaussian() noexcept {
  // Box-Muller on 53-bit uniforms; u1 in (0, 1] so the log is finite.
  const double u1 = 1.0 - static_cast<double>(mNoise() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(mNoise() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(cTwoPi * u2);
}

bool VirtualRig::generate(std::size_t inMaxRows, ReadBatch& out) {
  const auto& c = mConfig;
  auto& block = out.samples;
  if (block.channels.empty()) {
    block.channels = c.channels;
    block.tick_resolution_s = c.tick_resolution_s;
  }
  const std::size_t width = c.channels.size();
  const double dropout_p = c.dropout_rate_hz / c.sample_rate_hz;
  const auto dropout_len = std::max<std::int64_t>(1, std::llround(c.dropout_s * c.sample_rate_hz));
  for (std::size_t row = 0; row < inMaxRows && mNext < mTotal; ++row, ++mNext) {
    const std::int64_t tick = tick_of(mNext);
    const double t = static_cast<double>(tick) * c.tick_resolution_s;
    const double env = envelope(t);
    std::array<double, 3> sine{}, accel_sine{};  // accel_sine: the harmonic weighted by its (2 w)^2 / w^2
    for (int a = 0; a < 3; ++a) {
      const double phase = phase_integral_rad(a, t) + c.phase_rad[static_cast<std::size_t>(a)];
      sine[static_cast<std::size_t>(a)] = accel_sine[static_cast<std::size_t>(a)] = std::sin(phase);
      if (c.harmonic2 != 0.0) {
        const double h = c.harmonic2 * std::sin(2.0 * phase + c.harmonic2_phase_rad);
        sine[static_cast<std::size_t>(a)] += h;
        accel_sine[static_cast<std::size_t>(a)] += 4.0 * h;
      }
    }
    if (dropout_p > 0) {
      const double u = static_cast<double>(mDropouts() >> 11) * 0x1.0p-53;
      if (u < dropout_p) {
        const auto ch = static_cast<std::size_t>(mDropouts() % width);
        mDropoutUntil[ch] = mNext + dropout_len;
        out.events.push_back({tick, EventKind::dropout,
                              fmt::format("virtual sensor dropout on {} for {} samples", c.channels[ch].name(), dropout_len)});
      }
    }
    block.ticks.push_back(tick);
    for (std::size_t k = 0; k < width; ++k) {
      const auto& ch = c.channels[k];
      const auto a = static_cast<std::size_t>(ch.axis);
      const double amp = env * mAmplitude_m[static_cast<std::size_t>(ch.table)][a];
      const double noise = gaussian();  // drawn even in a dropout, so dropouts leave the noise alone
      double v = 0.0;
      switch (ch.quantity) {
        case Quantity::displacement:
          v = c.offset_m + c.drift_m_s * t + amp * sine[a] + c.noise_m * noise;
          if (c.resolution_m > 0) v = std::round(v / c.resolution_m) * c.resolution_m;
          break;
        case Quantity::acceleration: {
          // The second derivative of the displacement's sine terms at the instantaneous
          // frequency (exact in the steady part; in the ramps the envelope's and the frequency's
          // own derivatives are left out). An accelerometer sees no offset or drift.
          const double w = cTwoPi * mFrequency_hz[a] * frequency_factor(t);
          v = -amp * w * w * accel_sine[a] + c.accel_noise_m_s2 * noise;
          break;
        }
        case Quantity::temperature:  // a slow 0.2 degC swing over 10 min, 0.01 degC noise
          v = c.temperature_c + 0.2 * std::sin(cTwoPi * t / 600.0) + 0.01 * noise;
          break;
        case Quantity::humidity:  // 0.5 % RH over 15 min, 0.1 % noise
          v = c.humidity + 0.005 * std::sin(cTwoPi * t / 900.0) + 0.001 * noise;
          break;
      }
      if (mNext < mDropoutUntil[k]) v = std::numeric_limits<double>::quiet_NaN();
      block.values_m.push_back(v);
    }
  }
  return mNext < mTotal;
}

LogMetadata VirtualRig::metadata() const {
  const auto& c = mConfig;
  LogMetadata m;
  m.set("rig", "virtual");
  m.set("sensor", fmt::format("virtual laser triangulation, noise {:g} mm rms, resolution {:g} mm", c.noise_m * 1e3,
                              c.resolution_m * 1e3));
  m.set("sample_rate_hz", fmt::format("{:g}", c.sample_rate_hz));
  m.set("duration_s", fmt::format("{:g}", c.duration_s));
  m.set("seed", fmt::format("{}", c.seed));
  m.set("motor", fmt::format("{:g} r/min at {:g} Hz, slip {:g} (Eq. 2)", c.motor.rating.rated_speed_rpm,
                             c.motor.rating.rated_frequency_hz, c.motor.slip));
  m.set("ramp_up_s", fmt::format("{:g}", c.ramp_up_s));
  m.set("ramp_down_s", fmt::format("{:g}", c.ramp_down_s));
  if (c.offset_m != 0.0) m.set("offset_mm", fmt::format("{:g}", c.offset_m * 1e3));
  if (c.drift_m_s != 0.0) m.set("drift_mm_s", fmt::format("{:g}", c.drift_m_s * 1e3));
  if (c.dropout_rate_hz > 0.0) m.set("dropout_hz", fmt::format("{:g}", c.dropout_rate_hz));
  if (c.harmonic2 != 0.0) {
    m.set("h2", fmt::format("{:.10g}", c.harmonic2));
    m.set("h2_phase_rad", fmt::format("{:.10g}", c.harmonic2_phase_rad));
  }
  for (auto axis : model::kAxes) {
    const auto a = static_cast<std::size_t>(axis);
    const std::string name{"xyz"[a]};
    m.set("axis." + name + ".inverter_frequency_hz", fmt::format("{:.10g}", c.inverter_frequency_hz[a]));
    m.set("axis." + name + ".frequency_hz", fmt::format("{:.10g}", mFrequency_hz[a]));
    m.set("axis." + name + ".phase_rad", fmt::format("{:.10g}", steady_phase_rad(axis)));
  }
  for (const auto& ch : c.channels) {
    const auto a = static_cast<std::size_t>(ch.axis);
    if (ch.quantity == Quantity::displacement)
      m.set(ch.name() + ".amplitude_mm", fmt::format("{:.10g}", amplitude_m(ch.table, ch.axis) * 1e3));
    else if (ch.quantity == Quantity::acceleration)
      m.set(ch.name() + ".amplitude_m_s2",
            fmt::format("{:.10g}", amplitude_m(ch.table, ch.axis) * std::pow(cTwoPi * mFrequency_hz[a], 2)));
  }
  m.set("model", c.harmonic2 != 0.0 ? "S = A [sin(2 pi f t + phase_rad) + h2 sin(2 (2 pi f t + phase_rad) + h2_phase_rad)] "
                                      "in the steady part, t = time_s"
                                    : "S = A sin(2 pi f t + phase_rad) in the steady part, t = time_s");
  return m;
}

}  // namespace rigtwin::daq
