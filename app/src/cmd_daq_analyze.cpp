// `rigtwin daq analyze`: per-channel vibration estimates of a CSV log or a recorded sensor run
// (issue 4 "Estimation"): the steady window, the IEEE 1057 four-parameter sine fit (or the
// three-parameter fit at --known-frequency-hz), standard uncertainties, optional tracking over
// --window-s windows and the comparison with the motor model (Eq. 2, slip). A sensor run linked
// to an experiment is compared with that experiment's inverter settings, the rig's motor
// nameplates and, where the rig has one, its eccentric calibration (unless --inverter-hz is given).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_util.hpp"
#include "commands.hpp"
#include "daq_analyze_input.hpp"
#include "db_cli.hpp"
#include "rigtwin/daq/acceleration.hpp"
#include "rigtwin/daq/channel.hpp"
#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

struct AnalyzeArgs {
  std::string log, db = cDefaultDbFile, run, window_s, channels, inverter_hz, known_frequency_hz;
  std::string rated_speed_rpm = "2880", rated_frequency_hz = "50", slip = "0";
  bool whole_record = false;
  bool json = false;
};

struct ChannelResult {
  std::string channel;
  daq::Quantity quantity = daq::Quantity::displacement;
  std::optional<daq::VibrationEstimate> estimate;  ///< displacement (from acceleration: daq/acceleration.hpp)
  std::optional<daq::SineFitResult> acceleration;   ///< an accelerometer's own fit (m/s^2 in the _m fields)
  std::optional<daq::ChannelSummary> summary;       ///< temperature, humidity
  std::optional<daq::MotorComparison> motor;
  std::optional<daq::AmplitudeComparison> amplitude;
  std::vector<daq::TrackedEstimate> track;
  std::string error;
};

constexpr double kMm = 1e3;  // m -> mm at the boundary

std::string quantity_name(daq::Quantity q) {
  switch (q) {
    case daq::Quantity::displacement: return "displacement";
    case daq::Quantity::acceleration: return "acceleration";
    case daq::Quantity::temperature: return "temperature";
    case daq::Quantity::humidity: return "humidity";
  }
  return "";
}

nlohmann::json fit_json(const daq::SineFitResult& f) {
  return {{"amplitude_mm", f.amplitude_m * kMm},   {"amplitude_u_mm", f.amplitude_u_m * kMm},
          {"frequency_hz", f.frequency_hz},        {"frequency_u_hz", f.frequency_u_hz},
          {"phase_rad", f.phase_rad},              {"phase_u_rad", f.phase_u_rad},
          {"offset_mm", f.offset_m * kMm},         {"offset_u_mm", f.offset_u_m * kMm},
          {"residual_rms_mm", f.residual_rms_m * kMm},
          {"method", std::string(daq::to_string(f.method))},
          {"converged", f.converged},              {"iterations", f.iterations},
          {"low_confidence", f.low_confidence},    {"cycles", f.cycles},
          {"samples_used", f.samples_used},        {"samples_missing", f.samples_missing},
          {"samples_rejected", f.samples_rejected}};
}

nlohmann::json channel_json(const ChannelResult& r) {
  nlohmann::json j = {{"channel", r.channel}, {"quantity", quantity_name(r.quantity)}};
  if (r.summary) {
    // Stored units: degC for temperature, a fraction for humidity (reported in percent here).
    const double k = r.quantity == daq::Quantity::humidity ? 100.0 : 1.0;
    const std::string u = r.quantity == daq::Quantity::humidity ? "_percent" : "_c";
    j["mean" + u] = r.summary->mean * k;
    j["sd" + u] = r.summary->sd * k;
    j["min" + u] = r.summary->min * k;
    j["max" + u] = r.summary->max * k;
    j["samples_used"] = r.summary->samples;
    j["samples_missing"] = r.summary->missing;
    return j;
  }
  if (!r.estimate) {
    j["error"] = r.error;
    return j;
  }
  j.update(fit_json(r.estimate->fit));
  const daq::SteadyWindow& w = r.estimate->window;
  j["steady_window"] = {{"found", w.found}, {"start_s", w.start_s}, {"end_s", w.end_s}, {"reason", w.reason}};
  if (r.acceleration) {
    const auto& f = *r.acceleration;
    j["from_acceleration"] = true;
    j["acceleration"] = {{"amplitude_m_s2", f.amplitude_m},  {"amplitude_u_m_s2", f.amplitude_u_m},
                         {"phase_rad", f.phase_rad},         {"offset_m_s2", f.offset_m},
                         {"residual_rms_m_s2", f.residual_rms_m}};
    j["steady_window"]["plateau_amplitude_m_s2"] = w.plateau_amplitude;
  } else {
    j["steady_window"]["plateau_amplitude_mm"] = w.plateau_amplitude * kMm;
  }
  if (r.motor) {
    const auto& m = *r.motor;
    j["motor"] = {{"inverter_frequency_hz", m.inverter_frequency_hz},
                  {"predicted_frequency_hz", m.predicted_frequency_hz},
                  {"nameplate_frequency_hz", m.nameplate_frequency_hz},
                  {"difference_hz", m.difference_hz},
                  {"difference_sigma", m.difference_sigma},
                  {"implied_slip", m.implied_slip},
                  {"implied_slip_u", m.implied_slip_u}};
  }
  if (r.amplitude) {
    const auto& c = *r.amplitude;
    j["eccentric"] = {{"setting", c.setting}, {"predicted_amplitude_mm", c.predicted_amplitude_m * kMm},
                      {"difference_mm", c.difference_m * kMm}, {"relative_difference", c.relative_difference},
                      {"difference_sigma", c.difference_sigma}};
  }
  if (!r.track.empty()) {
    nlohmann::json t = nlohmann::json::array();
    for (const auto& e : r.track) {
      nlohmann::json k = {{"start_s", e.start_s}, {"end_s", e.end_s}, {"ok", e.ok}};
      if (e.ok) {
        k.update(fit_json(e.fit));
      } else {
        k["error"] = e.error;
      }
      t.push_back(std::move(k));
    }
    j["track"] = std::move(t);
  }
  return j;
}

void print_text(const AnalysisInput& in, const std::vector<ChannelResult>& results) {
  std::cout << fmt::format("{}: {} samples, {:.3f} s .. {:.3f} s{}\n", in.source, in.t_s.size(), in.t_s.front(),
                           in.t_s.back(), in.bad_lines ? fmt::format(", {} bad lines", in.bad_lines) : "");
  std::cout << fmt::format("{:<9} {:>22} {:>24} {:>19} {:>22} {:>11} {:>19}  {}\n", "channel", "amplitude_mm",
                           "frequency_hz", "phase_rad", "offset_mm", "resid_mm", "steady_window_s", "method");
  for (const auto& r : results) {
    if (r.summary) {
      const bool rh = r.quantity == daq::Quantity::humidity;
      const double k = rh ? 100.0 : 1.0;
      std::cout << fmt::format("{:<9} mean {:.4f} {} (sd {:.2g}, {:.4f} .. {:.4f}; {} samples)\n", r.channel,
                               r.summary->mean * k, rh ? "% RH" : "degC", r.summary->sd * k, r.summary->min * k,
                               r.summary->max * k, r.summary->samples);
      continue;
    }
    if (!r.estimate) {
      std::cout << fmt::format("{:<9} error: {}\n", r.channel, r.error);
      continue;
    }
    const auto& f = r.estimate->fit;
    const auto& w = r.estimate->window;
    std::cout << fmt::format("{:<9} {:>10.6f} ± {:<9.2e} {:>11.6f} ± {:<9.2e} {:>7.4f} ± {:<8.1e} {:>10.6f} ± {:<9.2e} "
                             "{:>11.3e} {:>8.3f}-{:<8.3f}{} {}{}\n",
                             r.channel, f.amplitude_m * kMm, f.amplitude_u_m * kMm, f.frequency_hz, f.frequency_u_hz,
                             f.phase_rad, f.phase_u_rad, f.offset_m * kMm, f.offset_u_m * kMm,
                             f.residual_rms_m * kMm, w.start_s, w.end_s, w.found ? " " : "*",
                             daq::to_string(f.method), f.low_confidence ? " (LOW CONFIDENCE)" : "");
    if (r.acceleration)
      std::cout << fmt::format("          from acceleration {:.6g} ± {:.2g} m/s^2 (A = a / (2 pi f)^2; bias {:+.3g} m/s^2 "
                               "not integrated)\n",
                               r.acceleration->amplitude_m, r.acceleration->amplitude_u_m, r.acceleration->offset_m);
    if (r.motor) {
      const auto& m = *r.motor;
      std::cout << fmt::format("          motor: inverter {:.3f} Hz -> predicted {:.4f} Hz, measured - predicted "
                               "{:+.4f} Hz ({:+.1f} u), implied slip {:.4f} ± {:.1e}\n",
                               m.inverter_frequency_hz, m.predicted_frequency_hz, m.difference_hz,
                               m.difference_sigma, m.implied_slip, m.implied_slip_u);
    }
    if (r.amplitude) {
      const auto& c = *r.amplitude;
      std::cout << fmt::format("          eccentric: setting {:g} -> calibrated {:.4f} mm, measured - calibrated "
                               "{:+.4f} mm ({:+.1f} %)\n",
                               c.setting, c.predicted_amplitude_m * kMm, c.difference_m * kMm, 100.0 * c.relative_difference);
    }
    for (const auto& e : r.track) {
      if (e.ok) {
        std::cout << fmt::format("          [{:8.3f}, {:8.3f}) s  A {:.6f} mm  f {:.6f} Hz  phi {:+.4f} rad{}\n",
                                 e.start_s, e.end_s, e.fit.amplitude_m * kMm, e.fit.frequency_hz, e.fit.phase_rad,
                                 e.fit.low_confidence ? "  (low confidence)" : "");
      } else {
        std::cout << fmt::format("          [{:8.3f}, {:8.3f}) s  {}\n", e.start_s, e.end_s, e.error);
      }
    }
  }
  if (std::any_of(results.begin(), results.end(), [](const ChannelResult& r) {
        return r.estimate && !r.estimate->window.found;
      })) {
    std::cout << "* no steady window found: the whole record was fitted\n";
  }
}

std::int64_t parse_run_id(const std::string& text) {
  const double id = parse_number(text, "--run");
  if (id < 1 || id != static_cast<double>(static_cast<std::int64_t>(id))) {
    throw InputError("--run", fmt::format("expected a sensor run id (a positive integer), got '{}'", text));
  }
  return static_cast<std::int64_t>(id);
}

void run_analyze(const AnalyzeArgs& a) {
  if (a.log.empty() == a.run.empty()) {
    throw InputError("--log", "give either --log FILE or --db FILE --run ID");
  }
  // Validate every flag before the (possibly long) load.
  std::optional<double> window_s, known_f;
  if (!a.window_s.empty()) window_s = require_positive(parse_number(a.window_s, "--window-s"), "--window-s");
  if (!a.known_frequency_hz.empty()) {
    known_f = require_positive(parse_number(a.known_frequency_hz, "--known-frequency-hz"), "--known-frequency-hz");
  }
  std::vector<double> inverter;
  if (!a.inverter_hz.empty()) {
    inverter = parse_number_list(a.inverter_hz, "--inverter-hz");
    if (inverter.size() != 1 && inverter.size() != 3) {
      throw InputError("--inverter-hz", fmt::format("expected one frequency or three (x,y,z), got {}", inverter.size()));
    }
    for (double f : inverter) require_positive(f, "--inverter-hz");
  }
  model::MotorModel motor;
  motor.rating.rated_speed_rpm = require_positive(parse_number(a.rated_speed_rpm, "--rated-speed-rpm"), "--rated-speed-rpm");
  motor.rating.rated_frequency_hz =
      require_positive(parse_number(a.rated_frequency_hz, "--rated-frequency-hz"), "--rated-frequency-hz");
  motor.slip = require_non_negative(parse_number(a.slip, "--slip"), "--slip");
  if (motor.slip >= 1.0) throw InputError("--slip", fmt::format("must be in [0, 1), got {}", motor.slip));

  const AnalysisInput in = a.log.empty() ? load_analysis_run(a.db, parse_run_id(a.run)) : load_analysis_log(a.log);
  const std::vector<std::size_t> columns = select_channels(in, split_names(a.channels));

  // The run's experiment, if any: per-axis inverter frequency and eccentric setting, the rig's
  // motor per axis (Eq. 2) and its eccentric calibration. --inverter-hz overrides the experiment.
  struct AxisContext {
    std::optional<model::MotorModel> motor;
    double inverter_hz = 0.0;
    double setting = 0.0;
  };
  std::array<AxisContext, 3> axis_ctx{};
  // Per axis: the rig's eccentric calibration valid when the experiment was made.
  std::array<std::optional<model::EccentricCalibration>, 3> calibration{};
  if (inverter.empty() && in.experiment_id) {
    with_db_errors([&] {
      auto conn = open_db_for_read(a.db);
      const db::Experiment e = db::get_experiment(conn, *in.experiment_id);
      const auto rig = db::find_rig(conn, std::to_string(e.rig_id));
      for (std::size_t ax = 0; ax < 3; ++ax) {
        axis_ctx[ax].inverter_hz = e.inverter_frequency_hz[ax];
        axis_ctx[ax].setting = e.eccentric_setting[ax];
        if (!rig) continue;
        for (const auto& m : rig->motors) {
          if (m.axis == "xyz"[ax]) axis_ctx[ax].motor = model::MotorModel{{m.rated_speed_rpm, m.rated_frequency_hz}, 0.0};
        }
      }
      for (std::size_t ax = 0; rig && ax < 3; ++ax) {
        const auto rec = db::eccentric_calibration_at(conn, rig->id, "xyz"[ax], e.created_at);
        if (!rec) continue;
        try {
          calibration[ax] = rec->table();
          spdlog::debug("axis {}: eccentric calibration {} ({}) valid at {}", "xyz"[ax], rec->id,
                        rec->calibrated_on.value_or("undated"), e.created_at);
        } catch (const InputError& err) {
          spdlog::warn("rig '{}': eccentric calibration {} unusable, no amplitude comparison: {}", rig->name, rec->id,
                       err.what());
        }
      }
    });
  }

  daq::VibrationEstimateOptions opt;
  opt.find_steady_window = !a.whole_record;
  std::vector<ChannelResult> results;
  for (std::size_t c : columns) {
    ChannelResult r;
    r.channel = in.channels[c];
    const std::vector<double>& y = in.values_m[c];
    const auto kind = daq::parse_channel(r.channel);
    r.quantity = kind ? kind->quantity : daq::Quantity::displacement;
    if (kind && !kind->vibrates()) {  // temperature, humidity: summarised, not fitted
      r.summary = daq::summarize_channel(y);
      results.push_back(std::move(r));
      continue;
    }
    try {
      if (known_f) {
        daq::VibrationEstimate e;
        if (a.whole_record) {
          e.window.start_s = in.t_s.front();
          e.window.end_s = in.t_s.back();
          e.window.end = in.t_s.size();
          e.window.reason = "steady-window search off";
        } else {
          e.window = daq::find_steady_window(in.t_s, y, *known_f, opt.steady);
        }
        const std::size_t n = e.window.end - e.window.begin;
        e.fit = daq::fit_sine_3param(std::span(in.t_s).subspan(e.window.begin, n),
                                     std::span(y).subspan(e.window.begin, n), *known_f, opt.fit);
        r.estimate = e;
      } else {
        r.estimate = daq::estimate_vibration(in.t_s, y, opt);
      }
      if (r.quantity == daq::Quantity::acceleration) {
        r.acceleration = r.estimate->fit;
        r.estimate->fit = daq::displacement_from_acceleration(r.estimate->fit);
      }
      const auto ch = daq::parse_channel(r.channel);
      const AxisContext& ctx = axis_ctx[static_cast<std::size_t>(ch->axis)];
      if (!inverter.empty()) {
        const double f_inv = inverter.size() == 3 ? inverter[static_cast<std::size_t>(ch->axis)] : inverter[0];
        r.motor = daq::compare_with_motor(r.estimate->fit, f_inv, motor);
      } else if (ctx.inverter_hz > 0.0) {
        r.motor = daq::compare_with_motor(r.estimate->fit, ctx.inverter_hz, ctx.motor.value_or(motor));
      }
      const auto& axis_calibration = calibration[static_cast<std::size_t>(ch->axis)];
      if (axis_calibration && ctx.inverter_hz > 0.0) {
        try {
          r.amplitude = daq::compare_with_calibration(r.estimate->fit, *axis_calibration, ctx.setting, ch->axis);
        } catch (const InputError& err) {
          spdlog::warn("{}: no amplitude comparison: {}", r.channel, err.what());
        }
      }
      if (window_s) {
        r.track = daq::track_vibration(in.t_s, y, *window_s, opt.fit);
        if (r.acceleration)
          for (auto& e : r.track)
            if (e.ok) e.fit = daq::displacement_from_acceleration(e.fit);
      }
      if (r.estimate->fit.low_confidence) {
        spdlog::warn("{}: low-confidence fit ({:.2f} cycles, {})", r.channel, r.estimate->fit.cycles,
                     r.estimate->fit.converged ? "converged" : "not converged");
      }
    } catch (const InputError& e) {
      r.error = e.what();
      spdlog::warn("{}: cannot analyse: {}", r.channel, r.error);
    }
    results.push_back(std::move(r));
  }

  if (a.json) {
    nlohmann::json j = {{"source", in.source}, {"samples", in.t_s.size()}, {"bad_lines", in.bad_lines},
                        {"start_s", in.t_s.front()}, {"end_s", in.t_s.back()}};
    if (in.experiment_id) j["experiment_id"] = *in.experiment_id;
    nlohmann::json chans = nlohmann::json::array();
    for (const auto& r : results) chans.push_back(channel_json(r));
    j["channels"] = std::move(chans);
    print_json(j);
  } else {
    print_text(in, results);
  }
  if (std::none_of(results.begin(), results.end(),
                   [](const ChannelResult& r) { return r.estimate.has_value() || r.summary.has_value(); })) {
    throw InputError("--channels", "no channel could be analysed: " + results.front().error);
  }
}

}  // namespace

void add_daq_analyze_subcommand(CLI::App& daq) {
  auto a = std::make_shared<AnalyzeArgs>();
  auto* cmd = daq.add_subcommand(
      "analyze", "per-channel amplitude, frequency, phase and offset (IEEE 1057 sine fit) with uncertainties");
  cmd->add_option("--log", a->log, "CSV log (docs/daq-format.md)");
  add_db_option(cmd, a->db, "project SQLite file, with --run");
  cmd->add_option("--run", a->run, "sensor run id in --db (see `rigtwin daq runs`)");
  cmd->add_option("--channels", a->channels, "comma-separated channels, e.g. top.x,top.y (default: all)");
  cmd->add_option("--window-s", a->window_s, "also track the fit over consecutive windows of this length (s)");
  cmd->add_option("--known-frequency-hz", a->known_frequency_hz,
                  "fit only A, phase and offset at this frequency (three-parameter fit)");
  cmd->add_flag("--whole-record", a->whole_record, "fit the whole record instead of the steady window");
  cmd->add_option("--inverter-hz", a->inverter_hz,
                  "inverter frequency (Hz), one value or x,y,z: compare with Eq. 2 and give the implied slip");
  cmd->add_option("--rated-speed-rpm", a->rated_speed_rpm, "motor nameplate speed N_e (r/min)")->capture_default_str();
  cmd->add_option("--rated-frequency-hz", a->rated_frequency_hz, "motor nameplate frequency f_e (Hz)")
      ->capture_default_str();
  cmd->add_option("--slip", a->slip, "extra load slip of the motor model for the prediction")->capture_default_str();
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([a] { run_analyze(*a); });
}

}  // namespace rigtwin::app
