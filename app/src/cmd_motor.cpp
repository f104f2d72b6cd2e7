// `rigtwin motor`: vibration-motor speed at an inverter frequency (seed paper Eq. 2), and with an
// amplitude the vibration intensity (Eq. 17); `rigtwin motor fit`: effective rated speed and
// slip from (inverter frequency, measured vibration frequency) pairs.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/model/motor.hpp"

namespace rigtwin::app {

namespace {

struct MotorArgs {
  std::string rated_speed_rpm = "2880";
  std::string rated_frequency_hz = "50";
  std::string frequency_hz;
  std::string slip = "0";
  std::string amplitude_mm;
  std::string db = cDefaultDbFile, rig, axis;  // --rig R --axis A: the nameplate stored for that motor
  CLI::Option* speed_option = nullptr;
  CLI::Option* frequency_option = nullptr;
  bool json = false;
};

struct FitArgs {
  std::string rated_speed_rpm = "2880";
  std::string rated_frequency_hz = "50";
  std::string samples;
  bool json = false;
};

model::MotorRating parse_rating(const std::string& speed, const std::string& freq) {
  return {require_positive(parse_number(speed, "--rated-speed-rpm"), "--rated-speed-rpm"),
          require_positive(parse_number(freq, "--rated-frequency-hz"), "--rated-frequency-hz")};
}

std::pair<CLI::Option*, CLI::Option*> add_rating_options(CLI::App& cmd, std::string& speed, std::string& freq) {
  return {cmd.add_option("--rated-speed-rpm", speed, "nameplate speed N_e (r/min)")->capture_default_str(),
          cmd.add_option("--rated-frequency-hz", freq, "nameplate frequency f_e (Hz)")->capture_default_str()};
}

/// The nameplate stored for rig `a.rig`'s motor on `a.axis` (`rigtwin rig set-motor`).
model::MotorRating stored_rating(const MotorArgs& a) {
  if (a.speed_option->count() > 0 || a.frequency_option->count() > 0) {
    throw InputError(a.speed_option->count() > 0 ? "--rated-speed-rpm" : "--rated-frequency-hz",
                     "give either --rig with --axis (the stored nameplate) or the nameplate's values, not both");
  }
  if (a.axis != "x" && a.axis != "y" && a.axis != "z")
    throw InputError("--axis", fmt::format("expected x, y or z with --rig, got '{}'", a.axis));
  std::optional<model::MotorRating> r;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const db::Rig rig = db::require_rig(conn, a.rig);
    for (const auto& m : rig.motors)
      if (m.axis == a.axis[0]) r = model::MotorRating{m.rated_speed_rpm, m.rated_frequency_hz};
    if (!r) {
      throw InputError("--axis", fmt::format("rig '{}' has no {} motor nameplate (see `rigtwin rig set-motor`)",
                                             rig.name, a.axis));
    }
  }, {{"rig", "--rig"}});
  return *r;
}

void run_motor(const MotorArgs& a) {
  if (a.frequency_hz.empty()) {
    throw InputError("--frequency-hz", "required: the inverter output frequency (Hz)");
  }
  if (a.rig.empty() && !a.axis.empty()) throw InputError("--axis", "goes with --rig (the rig whose motor it is)");
  model::MotorModel motor;
  motor.rating = a.rig.empty() ? parse_rating(a.rated_speed_rpm, a.rated_frequency_hz) : stored_rating(a);
  const double f = require_non_negative(parse_number(a.frequency_hz, "--frequency-hz"), "--frequency-hz");
  motor.slip = require_non_negative(parse_number(a.slip, "--slip"), "--slip");
  if (motor.slip >= 1.0) throw InputError("--slip", "must be in [0, 1), got " + a.slip);

  nlohmann::ordered_json j;
  j["rated_speed_rpm"] = motor.rating.rated_speed_rpm;
  j["rated_frequency_hz"] = motor.rating.rated_frequency_hz;
  j["inverter_frequency_hz"] = f;
  j["slip"] = motor.slip;
  j["speed_rpm"] = motor.speed_rpm(f);
  j["speed_rev_s"] = motor.speed_rev_s(f);
  j["excitation_frequency_hz"] = motor.excitation_frequency_hz(f);
  if (!a.amplitude_mm.empty()) {
    const double amp_mm = require_non_negative(parse_number(a.amplitude_mm, "--amplitude-mm"), "--amplitude-mm");
    const model::SineMotion s{amp_mm * 1e-3, motor.excitation_frequency_hz(f), 0.0};
    j["amplitude_mm"] = amp_mm;
    j["peak_velocity_m_s"] = s.peak_velocity_m_s();
    j["peak_acceleration_m_s2"] = s.peak_acceleration_m_s2();
    j["vibration_intensity"] = s.intensity();
  }
  spdlog::debug("motor: Eq. 2 with N_e={} r/min, f_e={} Hz, slip={}", motor.rating.rated_speed_rpm,
                motor.rating.rated_frequency_hz, motor.slip);
  if (a.json) {
    print_json(j);
    return;
  }
  for (const auto& [key, value] : j.items()) std::cout << fmt::format("{:<24} {:.10g}\n", key, value.get<double>());
}

// "30:28.5,40:38.1": inverter Hz ':' measured Hz, pairs separated by commas or spaces.
std::vector<model::MotorSample> parse_samples(const std::string& text) {
  std::vector<model::MotorSample> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find_first_of(", ", start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    if (!item.empty()) {
      const std::string where = "--samples[" + std::to_string(out.size()) + "]";
      const auto colon = item.find(':');
      if (colon == std::string::npos) {
        throw InputError(where, "expected INVERTER_HZ:MEASURED_HZ, got '" + item + "'");
      }
      const double fi = require_positive(parse_number(item.substr(0, colon), where), where);
      const double fm = require_positive(parse_number(item.substr(colon + 1), where), where);
      out.push_back({fi, fm});
    }
    start = end + 1;
  }
  if (out.empty()) throw InputError("--samples", "expected at least one INVERTER_HZ:MEASURED_HZ pair");
  return out;
}

void run_fit(const FitArgs& a) {
  const auto rating = parse_rating(a.rated_speed_rpm, a.rated_frequency_hz);
  const auto samples = parse_samples(a.samples);
  const model::MotorFit fit = model::fit_motor(rating, samples);
  nlohmann::ordered_json j;
  j["sample_count"] = fit.sample_count;
  j["effective_rated_speed_rpm"] = fit.effective_rated_speed_rpm;
  j["slip"] = fit.slip;
  // NaN (one sample: no residual degrees of freedom) prints as null.
  j["slip_standard_uncertainty"] = fit.slip_standard_uncertainty;
  j["residual_rms_hz"] = fit.residual_rms_hz;
  if (a.json) {
    print_json(j);
    return;
  }
  for (const auto& [key, value] : j.items()) {
    if (value.is_number()) {
      std::cout << fmt::format("{:<26} {:.10g}\n", key, value.get<double>());
    } else {
      std::cout << fmt::format("{:<26} n/a\n", key);
    }
  }
}

}  // namespace

void add_motor_command(CLI::App& root) {
  auto args = std::make_shared<MotorArgs>();
  auto fit_args = std::make_shared<FitArgs>();
  CLI::App* cmd = root.add_subcommand(
      "motor", "vibration-motor speed at an inverter frequency (Eq. 2); with --amplitude-mm, Gamma (Eq. 17)");
  std::tie(args->speed_option, args->frequency_option) =
      add_rating_options(*cmd, args->rated_speed_rpm, args->rated_frequency_hz);
  add_db_option(cmd, args->db, "SQLite file, with --rig");
  cmd->add_option("--rig", args->rig, "use the nameplate stored for this rig's motor on --axis (rig set-motor)");
  cmd->add_option("--axis", args->axis, "x, y or z, with --rig");
  cmd->add_option("--frequency-hz", args->frequency_hz, "inverter output frequency f (Hz)");
  cmd->add_option("--slip", args->slip, "extra slip under load beyond the nameplate's, in [0, 1)")
      ->capture_default_str();
  cmd->add_option("--amplitude-mm", args->amplitude_mm, "vibration amplitude A (mm) for Gamma = A w^2 / g");
  cmd->add_flag("--json", args->json, "print JSON");
  cmd->require_subcommand(0, 1);

  CLI::App* fit = cmd->add_subcommand("fit", "fit effective rated speed and slip from measured frequencies");
  add_rating_options(*fit, fit_args->rated_speed_rpm, fit_args->rated_frequency_hz);
  fit->add_option("--samples", fit_args->samples, "pairs INVERTER_HZ:MEASURED_HZ, e.g. \"30:28.5,40:38.1\"")
      ->required();
  fit->add_flag("--json", fit_args->json, "print JSON");
  fit->callback([fit_args] { run_fit(*fit_args); });

  cmd->callback([fit, args] {
    if (fit->parsed()) return;
    run_motor(*args);
  });
}

}  // namespace rigtwin::app
