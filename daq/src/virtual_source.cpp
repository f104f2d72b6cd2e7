// virtual: URIs -> VirtualRigConfig, and the virtual rig as a paced or unpaced SampleSource.
#include <algorithm>
#include <cmath>
#include <thread>

#include <fmt/format.h>

#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {
namespace {

/// "0:0.1:0.1:0.05,100:1.0:1.0:0.5" — setting:ax:ay:az in mm per point.
model::EccentricCalibration parse_calibration(const SourceUri& uri, const std::string& text) {
  std::vector<model::EccentricPoint> points;
  std::vector<std::string_view> items, parts;
  split_fields(text, ',', items);
  for (auto item : items) {
    split_fields(trim(item), ':', parts);
    if (parts.size() != 4) {
      throw InputError(uri.where("cal_mm"), fmt::format("expected setting:ax:ay:az (mm) per point, got '{}'", item));
    }
    model::EccentricPoint p;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto v = parse_double(trim(parts[i]));
      if (!v || !std::isfinite(*v)) throw InputError(uri.where("cal_mm"), fmt::format("not a number: '{}'", parts[i]));
      if (i == 0) p.setting = *v;
      else p.amplitude_m[i - 1] = *v * 1e-3;
    }
    points.push_back(p);
  }
  return model::EccentricCalibration(std::move(points), 0.0);
}

}  // namespace

VirtualRigConfig virtual_rig_config_from_uri(const SourceUri& uri) {
  std::vector<std::string_view> known{"table", "channels", "f", "fx", "fy", "fz", "rated_rpm", "rated_hz", "slip",
                                      "a_mm", "ax_mm", "ay_mm", "az_mm", "eccentric", "cal_mm", "px_rad", "py_rad",
                                      "pz_rad", "noise_mm", "resolution_mm", "offset_mm", "drift_mm_s", "dropout_hz",
                                      "dropout_ms", "ramp_up_s", "ramp_down_s", "rate_hz", "duration_s", "seed",
                                      "speed", "block_rows", "h2", "h2_phase_rad", "accel", "env", "accel_noise_m_s2",
                                      "temperature_c", "humidity_percent"};
  VirtualRigConfig c;
  for (const auto& [key, value] : uri.query) {
    // Per-table amplitude overrides: top.ax_mm=0.4
    const auto dot = key.find('.');
    if (dot != std::string::npos) {
      const auto table = model::parse_table(key.substr(0, dot));
      const std::string rest = key.substr(dot + 1);
      if (table && rest.size() == 5 && rest[0] == 'a' && rest.substr(2) == "_mm") {
        const auto axis = model::parse_axis(rest.substr(1, 1));
        if (axis) {
          c.amplitude_m[static_cast<std::size_t>(*table)][static_cast<std::size_t>(*axis)] = *uri.number(key) * 1e-3;
          continue;
        }
      }
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw InputError(uri.where(key), fmt::format("unknown virtual-rig option '{}' (see docs/daq-format.md)", key));
    }
  }
  if (const auto tables = uri.get("table"); tables && *tables != "all") {
    std::vector<std::string_view> names;
    split_fields(*tables, ',', names);
    for (auto n : names) {
      const auto t = model::parse_table(trim(n));
      if (!t) throw InputError(uri.where("table"), fmt::format("expected top|middle|bottom|all, got '{}'", n));
      for (auto a : model::kAxes) c.channels.push_back({*t, a});
    }
  }
  // accel=1: an accelerometer beside each displacement sensor; env=1: each table's temperature
  // and humidity (issue 18's channel kinds), after the displacement channels.
  const bool accel = uri.number("accel", 0.0) != 0.0, env = uri.number("env", 0.0) != 0.0;
  if ((accel || env) && uri.get("channels"))
    throw InputError(uri.where(accel ? "accel" : "env"), "name the channels in channels= instead (e.g. top.z.accel)");
  if (accel || env) {
    if (c.channels.empty()) {
      const auto all = all_channels();
      c.channels.assign(all.begin(), all.end());
    }
    const std::vector<Channel> displacement = c.channels;
    if (accel)
      for (const auto& d : displacement) c.channels.push_back({d.table, d.axis, Quantity::acceleration});
    if (env)
      for (const auto& d : displacement)
        if (d.axis == model::Axis::x) {
          c.channels.push_back({d.table, model::Axis::x, Quantity::temperature});
          c.channels.push_back({d.table, model::Axis::x, Quantity::humidity});
        }
  }
  if (const auto list = uri.get("channels")) {
    if (!c.channels.empty()) throw InputError(uri.where("channels"), "give table= or channels=, not both");
    std::vector<std::string_view> names;
    split_fields(*list, ',', names);
    for (auto n : names) {
      const auto ch = parse_channel(trim(n));
      if (!ch)
        throw InputError(uri.where("channels"),
                         fmt::format("unknown channel '{}' (e.g. top.x, top.x.accel, top.temperature, top.humidity)", n));
      if (std::find(c.channels.begin(), c.channels.end(), *ch) != c.channels.end()) {
        throw InputError(uri.where("channels"), fmt::format("channel {} given twice", n));
      }
      c.channels.push_back(*ch);
    }
  }
  c.motor.rating.rated_speed_rpm = uri.number("rated_rpm", c.motor.rating.rated_speed_rpm);
  c.motor.rating.rated_frequency_hz = uri.number("rated_hz", c.motor.rating.rated_frequency_hz);
  c.motor.slip = uri.number("slip", 0.0);
  const double f_all = uri.number("f", 30.0);
  const char* fkeys[3] = {"fx", "fy", "fz"};
  const char* akeys[3] = {"ax_mm", "ay_mm", "az_mm"};
  const char* pkeys[3] = {"px_rad", "py_rad", "pz_rad"};
  const double a_all = uri.number("a_mm", 0.5) * 1e-3;
  for (std::size_t a = 0; a < 3; ++a) {
    c.inverter_frequency_hz[a] = uri.number(fkeys[a], f_all);
    const double amp = uri.number(akeys[a], a_all * 1e3) * 1e-3;
    for (std::size_t t = 0; t < 3; ++t) {
      const std::string override_key = fmt::format("{}.{}", model::to_string(static_cast<model::Table>(t)), akeys[a]);
      if (!uri.get(override_key)) c.amplitude_m[t][a] = amp;
    }
    c.phase_rad[a] = uri.number(pkeys[a], 0.0);
  }
  if (const auto setting = uri.number("eccentric")) {
    const auto cal = uri.get("cal_mm");
    if (!cal) throw InputError(uri.where("eccentric"), "needs a calibration: cal_mm=setting:ax:ay:az,...");
    c.eccentric = parse_calibration(uri, *cal);
    c.eccentric_setting = *setting;
  } else if (uri.get("cal_mm")) {
    throw InputError(uri.where("cal_mm"), "needs eccentric=<setting>");
  }
  c.harmonic2 = uri.number("h2", 0.0);
  c.harmonic2_phase_rad = uri.number("h2_phase_rad", 0.0);
  c.noise_m = uri.number("noise_mm", c.noise_m * 1e3) * 1e-3;
  c.accel_noise_m_s2 = uri.number("accel_noise_m_s2", c.accel_noise_m_s2);
  c.temperature_c = uri.number("temperature_c", c.temperature_c);
  c.humidity = uri.number("humidity_percent", c.humidity * 100.0) * 1e-2;
  c.resolution_m = uri.number("resolution_mm", c.resolution_m * 1e3) * 1e-3;
  c.offset_m = uri.number("offset_mm", 0.0) * 1e-3;
  c.drift_m_s = uri.number("drift_mm_s", 0.0) * 1e-3;
  c.dropout_rate_hz = uri.number("dropout_hz", 0.0);
  c.dropout_s = uri.number("dropout_ms", c.dropout_s * 1e3) * 1e-3;
  c.ramp_up_s = uri.number("ramp_up_s", 0.0);
  c.ramp_down_s = uri.number("ramp_down_s", 0.0);
  c.sample_rate_hz = uri.number("rate_hz", c.sample_rate_hz);
  c.duration_s = uri.number("duration_s", c.duration_s);
  const double seed = uri.number("seed", 1.0);
  if (seed < 0 || seed != std::floor(seed) || seed > 9.0e15) {
    throw InputError(uri.where("seed"), fmt::format("expected a non-negative integer, got {}", seed));
  }
  c.seed = static_cast<std::uint64_t>(seed);
  return c;
}

VirtualSource::VirtualSource(SourceUri inUri) : mUri(std::move(inUri)), mRig(virtual_rig_config_from_uri(mUri)) {
  const std::string speed = mUri.get_or("speed", "max");
  if (speed != "max") {
    const double s = mUri.number("speed", 1.0);
    if (s <= 0) throw InputError(mUri.where("speed"), fmt::format("expected a factor > 0 or max, got '{}'", speed));
    mSpeed = s;
  }
  const double rows = mUri.number("block_rows", 4096);
  if (rows < 1 || rows > 1e7) throw InputError(mUri.where("block_rows"), "expected 1..1e7");
  mBlockRows = static_cast<std::size_t>(rows);
}

void VirtualSource::start() { mStopped = false; }

ReadBatch VirtualSource::read(std::chrono::milliseconds timeout) {
  ReadBatch out;
  if (mStopped || mRig.next_sample() >= mRig.total_samples()) {
    out.finished = true;
    return out;
  }
  std::size_t rows = mBlockRows;
  if (mSpeed) {  // paced: only the samples whose time has come, waiting up to the timeout
    // The clock starts at the first read, not at start(): a recorder opens its database in
    // between, and sample 0 should leave when it is asked for.
    if (!mPacing) {
      mPacing = true;
      mWallStart = std::chrono::steady_clock::now();
    }
    const auto& c = mRig.config();
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto due = [&](std::int64_t sample) {
      const double t = static_cast<double>(mRig.tick_of(sample)) * c.tick_resolution_s / *mSpeed;
      return mWallStart + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t));
    };
    const auto first_due = due(mRig.next_sample());
    if (first_due > std::chrono::steady_clock::now()) std::this_thread::sleep_until(std::min(first_due, deadline));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - mWallStart).count();
    const auto ready = static_cast<std::int64_t>(std::floor(elapsed * *mSpeed * c.sample_rate_hz)) + 1 - mRig.next_sample();
    if (ready <= 0) return out;
    rows = std::min(rows, static_cast<std::size_t>(ready));
  }
  out.finished = !mRig.generate(rows, out);
  return out;
}

}  // namespace rigtwin::daq
