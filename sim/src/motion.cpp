// Container motion laws (motion.hpp): Eq. 15-16 sinusoid with ramp, the peer S2 1 - cos form and
// an interpolated measured series.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/motion.hpp"

namespace rigtwin::sim {
namespace {

constexpr double cTwoPi = 2.0 * std::numbers::pi;

// C1 ramp r(tau) and its derivative.
double ramp(double inTau, double inRamp) noexcept {
  if (inRamp <= 0.0 || inTau >= inRamp) return 1.0;
  if (inTau <= 0.0) return 0.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * inTau / inRamp));
}
double ramp_rate(double inTau, double inRamp) noexcept {
  if (inRamp <= 0.0 || inTau >= inRamp || inTau <= 0.0) return 0.0;
  return 0.5 * std::numbers::pi / inRamp * std::sin(std::numbers::pi * inTau / inRamp);
}

struct Displacement {
  double inT;
  double operator()(const NoMotion&) const noexcept { return 0.0; }
  double operator()(const SineMotion& m) const noexcept {
    const double tau = std::max(inT - m.start_s, 0.0);
    return m.amplitude_m * ramp(tau, m.ramp_s) * std::sin(cTwoPi * m.frequency_hz * tau + m.phase_rad);
  }
  double operator()(const OneMinusCosMotion& m) const noexcept {
    const double tau = std::max(inT - m.start_s, 0.0);
    return m.amplitude_m * (1.0 - std::cos(cTwoPi * m.frequency_hz * tau));
  }
  double operator()(const SampledMotion& m) const noexcept {
    if (m.times_s.empty()) return 0.0;
    if (inT <= m.times_s.front()) return m.displacement_m.front();
    if (inT >= m.times_s.back()) return m.displacement_m.back();
    const auto it = std::upper_bound(m.times_s.begin(), m.times_s.end(), inT);
    const auto k = static_cast<std::size_t>(it - m.times_s.begin());
    const double u = (inT - m.times_s[k - 1]) / (m.times_s[k] - m.times_s[k - 1]);
    return m.displacement_m[k - 1] + u * (m.displacement_m[k] - m.displacement_m[k - 1]);
  }
};

struct Velocity {
  double inT;
  double operator()(const NoMotion&) const noexcept { return 0.0; }
  double operator()(const SineMotion& m) const noexcept {
    if (inT < m.start_s) return 0.0;
    const double tau = inT - m.start_s;
    const double w = cTwoPi * m.frequency_hz;
    return m.amplitude_m * (ramp_rate(tau, m.ramp_s) * std::sin(w * tau + m.phase_rad) +
                            ramp(tau, m.ramp_s) * w * std::cos(w * tau + m.phase_rad));  // Eq. 16
  }
  double operator()(const OneMinusCosMotion& m) const noexcept {
    if (inT < m.start_s) return 0.0;
    const double w = cTwoPi * m.frequency_hz;
    return m.amplitude_m * w * std::sin(w * (inT - m.start_s));
  }
  double operator()(const SampledMotion& m) const noexcept {
    if (m.times_s.size() < 2 || inT < m.times_s.front() || inT >= m.times_s.back()) return 0.0;
    const auto it = std::upper_bound(m.times_s.begin(), m.times_s.end(), inT);
    const auto k = static_cast<std::size_t>(it - m.times_s.begin());
    return (m.displacement_m[k] - m.displacement_m[k - 1]) / (m.times_s[k] - m.times_s[k - 1]);
  }
};

struct PeakSpeed {
  double operator()(const NoMotion&) const noexcept { return 0.0; }
  double operator()(const SineMotion& m) const noexcept {
    const double w = cTwoPi * m.frequency_hz;
    return m.amplitude_m * (w + (m.ramp_s > 0.0 ? 0.5 * std::numbers::pi / m.ramp_s : 0.0));
  }
  double operator()(const OneMinusCosMotion& m) const noexcept { return m.amplitude_m * cTwoPi * m.frequency_hz; }
  double operator()(const SampledMotion& m) const noexcept {
    double v = 0.0;
    for (std::size_t k = 1; k < m.times_s.size(); ++k) {
      v = std::max(v, std::abs((m.displacement_m[k] - m.displacement_m[k - 1]) / (m.times_s[k] - m.times_s[k - 1])));
    }
    return v;
  }
};

struct PeakDisplacement {
  double operator()(const NoMotion&) const noexcept { return 0.0; }
  double operator()(const SineMotion& m) const noexcept { return m.amplitude_m; }
  double operator()(const OneMinusCosMotion& m) const noexcept { return 2.0 * m.amplitude_m; }
  double operator()(const SampledMotion& m) const noexcept {
    double d = 0.0;
    for (const double x : m.displacement_m) d = std::max(d, std::abs(x));
    return d;
  }
};

}  // namespace

double axis_displacement(const AxisMotion& inM, double inT) { return std::visit(Displacement{inT}, inM); }
double axis_velocity(const AxisMotion& inM, double inT) { return std::visit(Velocity{inT}, inM); }

namespace {
// The fade-out envelope e(t) and its rate (motion.hpp, ContainerMotion::fade_start_s).
double fade(const ContainerMotion& inM, double inT) noexcept {
  if (!(inT > inM.fade_start_s)) return 1.0;
  if (!(inM.fade_length_s > 0.0) || inT >= inM.fade_start_s + inM.fade_length_s) return 0.0;
  return 0.5 * (1.0 + std::cos(std::numbers::pi * (inT - inM.fade_start_s) / inM.fade_length_s));
}
double fade_rate(const ContainerMotion& inM, double inT) noexcept {
  if (!(inT > inM.fade_start_s) || !(inM.fade_length_s > 0.0) || inT >= inM.fade_start_s + inM.fade_length_s) {
    return 0.0;
  }
  return -0.5 * std::numbers::pi / inM.fade_length_s *
         std::sin(std::numbers::pi * (inT - inM.fade_start_s) / inM.fade_length_s);
}
bool fades(const ContainerMotion& inM) noexcept { return std::isfinite(inM.fade_start_s); }
}  // namespace

Vec3 ContainerMotion::displacement(double inT) const {
  const Vec3 d{axis_displacement(axes[0], inT), axis_displacement(axes[1], inT), axis_displacement(axes[2], inT)};
  return fades(*this) ? d * fade(*this, inT) : d;
}
Vec3 ContainerMotion::velocity(double inT) const {
  const Vec3 v{axis_velocity(axes[0], inT), axis_velocity(axes[1], inT), axis_velocity(axes[2], inT)};
  if (!fades(*this)) return v;
  const Vec3 d{axis_displacement(axes[0], inT), axis_displacement(axes[1], inT), axis_displacement(axes[2], inT)};
  return v * fade(*this, inT) + d * fade_rate(*this, inT);  // (e D)' = e D' + e' D
}
bool ContainerMotion::moves() const noexcept {
  return std::any_of(axes.begin(), axes.end(), [](const AxisMotion& m) { return !std::holds_alternative<NoMotion>(m); });
}
double ContainerMotion::peak_speed() const {
  double s2 = 0.0;
  for (const auto& a : axes) {
    // |(e D)'| <= |D'| + |e'| |D|, |e'| <= pi / (2 L).
    double v = std::visit(PeakSpeed{}, a);
    if (fades(*this) && fade_length_s > 0.0) v += 0.5 * std::numbers::pi / fade_length_s * std::visit(PeakDisplacement{}, a);
    s2 += v * v;
  }
  return std::sqrt(s2);
}
double lowest_frequency_hz(const ContainerMotion& inMotion) noexcept {
  double f = std::numeric_limits<double>::infinity();
  for (const auto& a : inMotion.axes) {
    if (const auto* s = std::get_if<SineMotion>(&a)) f = std::min(f, s->frequency_hz);
    if (const auto* c = std::get_if<OneMinusCosMotion>(&a)) f = std::min(f, c->frequency_hz);
  }
  return f;
}

void ContainerMotion::validate(const char* inWhere) const {
  static constexpr const char* cAxis[3] = {"x", "y", "z"};
  for (std::size_t k = 0; k < 3; ++k) {
    const std::string where = std::string(inWhere) + "." + cAxis[k];
    if (const auto* s = std::get_if<SineMotion>(&axes[k])) {
      if (!(s->amplitude_m >= 0.0)) throw InputError(where, "amplitude_m must be >= 0, got " + std::to_string(s->amplitude_m));
      if (!(s->frequency_hz > 0.0)) throw InputError(where, "frequency_hz must be > 0, got " + std::to_string(s->frequency_hz));
      if (!(s->ramp_s >= 0.0)) throw InputError(where, "ramp_s must be >= 0, got " + std::to_string(s->ramp_s));
    } else if (const auto* c = std::get_if<OneMinusCosMotion>(&axes[k])) {
      if (!(c->amplitude_m >= 0.0)) throw InputError(where, "amplitude_m must be >= 0, got " + std::to_string(c->amplitude_m));
      if (!(c->frequency_hz > 0.0)) throw InputError(where, "frequency_hz must be > 0, got " + std::to_string(c->frequency_hz));
    } else if (const auto* m = std::get_if<SampledMotion>(&axes[k])) {
      if (m->times_s.size() != m->displacement_m.size() || m->times_s.empty()) {
        throw InputError(where, "need as many displacements as times (and at least one), got " +
                                    std::to_string(m->times_s.size()) + " times and " +
                                    std::to_string(m->displacement_m.size()) + " displacements");
      }
      for (std::size_t i = 1; i < m->times_s.size(); ++i) {
        if (!(m->times_s[i] > m->times_s[i - 1])) {
          throw InputError(where, "times must increase strictly; sample " + std::to_string(i) + " is not after sample " +
                                      std::to_string(i - 1));
        }
      }
    }
  }
}

}  // namespace rigtwin::sim
