// ReportData from the database (see query.hpp).
#include "rigtwin/report/query.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "rigtwin/daq/vibration_estimate.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/eccentric.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/motor.hpp"
#include "rigtwin/twin/prediction.hpp"
#include "rigtwin/twin/run.hpp"
#include "rigtwin/twin/scene.hpp"
#include "rigtwin/twin/vibration.hpp"
#include "calibration_query.hpp"
#include "rigtwin/db/rig_records.hpp"

namespace rigtwin::report {
namespace {

using report::AmplitudeSeries;
using report::DensityPoint;

struct ExperimentFacts {
  db::Experiment e;
  std::optional<twin::MeasuredVibration> measured;
  std::optional<double> amplitude_m;  ///< nominal: calibration at the setting, else measured
  std::optional<double> frequency_hz; ///< measured, else the motor model's
  double setting = 0.0;
};

/// Per axis, the rig's eccentric calibration valid when the experiment was made.
std::array<std::optional<model::EccentricCalibration>, 3> calibration_at(db::Connection& conn, const db::Rig& rig,
                                                                         const std::string& when) {
  std::array<std::optional<model::EccentricCalibration>, 3> out{};
  for (std::size_t ax = 0; ax < 3; ++ax) {
    const auto rec = db::eccentric_calibration_at(conn, rig.id, "xyz"[ax], when);
    if (!rec) continue;
    try {
      out[ax] = rec->table();
    } catch (const InputError& e) {
      spdlog::warn("rig '{}': eccentric calibration {} unusable in the report: {}", rig.name, rec->id, e.what());
    }
  }
  return out;
}

std::optional<model::MotorModel> motor_of(const db::Rig& rig, char axis) {
  for (const auto& m : rig.motors)
    if (m.axis == axis) return model::MotorModel{{m.rated_speed_rpm, m.rated_frequency_hz}, 0.0};
  return std::nullopt;
}

std::string label_of(const db::Experiment& e) {
  std::string note = e.note.rfind("demo:", 0) == 0 ? e.note.substr(5) : e.note;
  return note.empty() ? fmt::format("experiment {}", e.id) : fmt::format("#{} {}", e.id, note);
}

std::optional<double> latest_result(const std::vector<db::SimulationRecord>& sims, const char* key) {
  return sims.empty() ? std::nullopt : sims.back().result(key);
}

double axis_max_amplitude(const db::SimulationRecord& s) {
  double a = 0.0;
  for (const auto& m : s.motion) a = std::max(a, m.amplitude_m);
  return a;
}

double axis_min_frequency(const db::SimulationRecord& s) {
  double f = s.motion.empty() ? 0.0 : s.motion.front().frequency_hz;
  for (const auto& m : s.motion) f = std::min(f, m.frequency_hz);
  return f;
}

AmplitudeSeries& series_for(report::DensitySweep& sw, double amplitude_m) {
  for (auto& a : sw.amplitudes)
    if (std::abs(a.amplitude_m - amplitude_m) <= 0.1 * amplitude_m) return a;
  sw.amplitudes.push_back({amplitude_m, {}, {}});
  return sw.amplitudes.back();
}

report::PsdComparison psd_of(const db::Powder& p) {
  report::PsdComparison c;
  c.powder = p.name;
  const model::SizeDistribution d = twin::powder_distribution(p);
  const model::SizeStats st = d.stats();
  switch (p.psd_kind) {
    case db::PsdKind::mono: c.model_label = fmt::format("mono, d = {:.1f} µm", p.psd_diameter_m * 1e6); break;
    case db::PsdKind::gaussian:
      c.model_label = fmt::format("Gaussian, mean {:.1f} µm, sd {:.1f} µm (Eq. 3)", p.psd_mean_m * 1e6, p.psd_std_m * 1e6);
      break;
    case db::PsdKind::lognormal:
      c.model_label = fmt::format("log-normal, d_g {:.1f} µm, σ_g {:.2f} (Eq. 6)", p.psd_geometric_mean_m * 1e6,
                                  p.psd_geometric_std);
      break;
    case db::PsdKind::measured: c.model_label = "measured table (cumulative %)"; break;
  }
  // The twin's draw: the same seeded sampling the twin's random insertion uses.
  c.sample_diameters_m = d.sample(2000, twin::TwinOptions{}.seed);
  if (p.psd_kind == db::PsdKind::mono) return c;
  const double lo = std::max(st.min_m, 0.0), hi = st.max_m;
  for (int i = 0; i <= 200; ++i) {
    const double x = lo + (hi - lo) * i / 200.0;
    c.model_diameter_m.push_back(x);
    c.model_pdf_per_m.push_back(d.pdf(x));
  }
  return c;
}

}  // namespace

report::ReportData load_report_data(db::Connection& conn, const ReportSource& source, const ReportSelection& sel) {
  report::ReportData data;
  data.database_path = source.database_path;
  data.generated_at = db::utc_now_iso8601();
  data.code_version = source.code_version;
  {
    std::vector<db::SimulationRecord> sweep_sims;
    if (!sel.series_name.empty()) {
      db::SimulationFilter f;
      f.series_name = sel.series_name;
      f.kind = db::SimulationKind::sweep;
      sweep_sims = db::list_simulations(conn, f);
      if (sweep_sims.empty()) throw InputError("series", fmt::format("no sweep named '{}' is stored (see `rigtwin twin "
                                                                       "list --kind sweep`)", sel.series_name));
      data.title = "rigtwin report: " + sel.series_name;
    } else {
      db::SimulationFilter f;
      f.kind = db::SimulationKind::sweep;
      sweep_sims = db::list_simulations(conn, f);
      data.title = "rigtwin report: experiments and twin";
    }
    std::vector<db::Experiment> exps;
    if (!sel.experiment_ids.empty()) {
      for (const auto id : sel.experiment_ids) {
        try {
          exps.push_back(db::get_experiment(conn, id));
        } catch (const InputError&) {
          throw InputError("experiments", fmt::format("experiment {} not found (see `rigtwin experiment list`)", id));
        }
      }
    } else {
      for (const auto& e : db::list_experiments(conn)) {
        if (!sel.series_name.empty() &&
            (e.powder_id != sweep_sims.front().powder_id || e.container_id != sweep_sims.front().container_id))
          continue;
        exps.push_back(e);
      }
    }
    std::map<std::int64_t, db::Rig> rigs;
    std::map<std::pair<std::int64_t, std::int64_t>, report::DensitySweep> sweeps;
    std::map<std::int64_t, db::Powder> powders;
    std::size_t traces = 0;
    for (const auto& e : exps) {
      if (!rigs.count(e.rig_id)) rigs[e.rig_id] = *db::find_rig(conn, std::to_string(e.rig_id));
      const db::Rig& rig = rigs[e.rig_id];
      const auto calib = calibration_at(conn, rig, e.created_at);
      if (!powders.count(e.powder_id)) powders[e.powder_id] = *db::find_powder(conn, std::to_string(e.powder_id));
      ExperimentFacts f{e, std::nullopt, std::nullopt, std::nullopt, 0.0};
      try {
        f.measured = twin::measured_vibration(conn, e);
      } catch (const InputError&) {
        // no (usable) sensor run: settings and densities only
      }
      report::ExperimentReport er;
      er.id = e.id;
      er.label = label_of(e);
      er.powder = e.powder_name;
      er.container = fmt::format("{} (D = {:.1f} mm)", e.container_name, e.container_diameter_m * 1e3);
      for (int ax = 0; ax < 3; ++ax) {
        const char axis = "xyz"[ax];
        report::AxisReport ar;
        ar.axis = axis;
        const double f_inv = e.inverter_frequency_hz[static_cast<std::size_t>(ax)];
        if (f_inv > 0.0) ar.settings = report::AxisSettings{f_inv, e.eccentric_setting[static_cast<std::size_t>(ax)]};
        const auto motor = motor_of(rig, axis);
        if (motor && f_inv > 0.0) ar.motor_model_frequency_hz = motor->excitation_frequency_hz(f_inv);
        if (f.measured) {
          for (const auto& m : f.measured->axes) {
            if (m.axis != axis) continue;
            const auto& fit = m.estimate.fit;
            ar.measured = report::AxisMeasurement{{fit.amplitude_m, fit.amplitude_u_m},
                                                  {fit.frequency_hz, fit.frequency_u_hz},
                                                  {fit.phase_rad, fit.phase_u_rad}};
            if (motor && f_inv > 0.0) ar.motor_model_slip = daq::compare_with_motor(fit, f_inv, *motor).implied_slip;
            if (m.moves) {
              f.amplitude_m = std::max(f.amplitude_m.value_or(0.0), fit.amplitude_m);
              f.frequency_hz = fit.frequency_hz;
            }
            if (m.moves && traces < sel.max_traces) {
              report::DisplacementTrace t;
              t.label = fmt::format("{}, {} table (sensor run {})", label_of(e), model::to_string(e.table), f.measured->run_id);
              t.axis = axis;
              // The steady window the fit was made on (not the motor's ramp-up before it).
              const auto& w = m.estimate.window;
              const std::size_t end = std::min(w.end, f.measured->t_s.size());
              const auto first = static_cast<std::ptrdiff_t>(std::min(w.begin, end));
              t.t_s.assign(f.measured->t_s.begin() + first, f.measured->t_s.begin() + static_cast<std::ptrdiff_t>(end));
              t.y_m.assign(m.y_m.begin() + first, m.y_m.begin() + static_cast<std::ptrdiff_t>(end));
              t.fit_amplitude_m = fit.amplitude_m;
              t.fit_frequency_hz = fit.frequency_hz;
              t.fit_phase_rad = fit.phase_rad;
              t.fit_offset_m = fit.offset_m;
              data.traces.push_back(std::move(t));
              ++traces;
            }
          }
        }
        if (ar.settings || ar.measured) er.axes.push_back(ar);
      }
      // Nominal amplitude: the calibration at the (largest) eccentric setting, else measured.
      std::optional<double> calibrated;
      for (int ax = 0; ax < 3; ++ax) {
        if (e.inverter_frequency_hz[static_cast<std::size_t>(ax)] <= 0.0) continue;
        f.setting = std::max(f.setting, e.eccentric_setting[static_cast<std::size_t>(ax)]);
        if (!f.frequency_hz) {
          if (const auto motor = motor_of(rig, "xyz"[ax]))
            f.frequency_hz = motor->excitation_frequency_hz(e.inverter_frequency_hz[static_cast<std::size_t>(ax)]);
        }
        if (const auto& c = calib[static_cast<std::size_t>(ax)]) {
          try {
            const double a = c->amplitude_m(e.eccentric_setting[static_cast<std::size_t>(ax)], static_cast<model::Axis>(ax));
            calibrated = std::max(calibrated.value_or(0.0), a);
          } catch (const InputError&) {
            // setting outside the calibration: fall back to the measured amplitude
          }
        }
      }
      if (calibrated) f.amplitude_m = calibrated;
      for (const auto& ph : e.phases) {
        const report::Uncertain u{ph.density.packing_density, ph.density.standard_uncertainty};
        (ph.phase == "before" ? er.density_before : er.density_after) = u;
      }
      db::SimulationFilter sf;
      sf.experiment_id = e.id;
      sf.kind = db::SimulationKind::twin;
      const auto twins = db::list_simulations(conn, sf);
      if (!twins.empty()) {
        er.simulated = report::SimulatedDensities{latest_result(twins, "packing_density_a"),
                                                  latest_result(twins, "packing_density_b"),
                                                  latest_result(twins, "packing_density_c"),
                                                  latest_result(twins, "packing_density_bulk_eq8"), twins.back().wall_s};
      }
      if (const auto preds = db::list_predictions(conn, e.id); !preds.empty()) {
        const db::PredictionRecord& p = preds.back();
        er.prediction = report::TwinPredictionReport{p.id,         {p.value, p.u}, p.extrapolated_to_s,
                                                     twin::law_label(p.law), p.replicas, p.converged,
                                                     p.particles};
      }
      data.experiments.push_back(er);
      // The sweep figure of this powder in this container.
      auto& sw = sweeps[{e.powder_id, e.container_id}];
      if (sw.name.empty()) {
        sw.name = fmt::format("{} in {}", e.powder_name, e.container_name);
        sw.powder = e.powder_name;
      }
      const auto after = er.density_after;
      if (f.amplitude_m && f.frequency_hz && after) {
        series_for(sw, *f.amplitude_m).experiments.push_back({*f.frequency_hz, after->value, after->uncertainty, er.label});
      }
      if (sweep_sims.empty() && er.prediction && f.amplitude_m && f.frequency_hz) {
        // The twin's prediction at the experiment's measured frequency, with its band.
        DensityPoint pt{*f.frequency_hz, er.prediction->value.value, er.prediction->value.uncertainty,
                        fmt::format("twin prediction {}, {:g} s", er.prediction->id, er.prediction->extrapolated_to_s)};
        pt.prediction = true;
        series_for(sw, *f.amplitude_m).simulations.push_back(pt);
      } else if (sweep_sims.empty() && !twins.empty() && f.amplitude_m) {
        const auto& s = twins.back();
        if (const auto bulk = s.result("packing_density_bulk_eq8"))
          series_for(sw, *f.amplitude_m).simulations.push_back({axis_min_frequency(s), *bulk, 0.0, fmt::format("twin {}", s.id)});
      }
    }
    for (const auto& s : sweep_sims) {
      if (!s.powder_id || !s.container_id) continue;
      // An optimisation's runs scatter over the box: they are the density map's, not a sweep's lines.
      if (sel.series_name.empty() && s.series_name.rfind(cOptimizeSeriesPrefix, 0) == 0) continue;
      const auto key = std::make_pair(*s.powder_id, *s.container_id);
      if (!sweeps.count(key)) continue;  // no experiment of that bed selected
      const auto bulk = s.result("packing_density_bulk_eq8");
      if (!bulk) continue;
      series_for(sweeps[key], axis_max_amplitude(s)).simulations.push_back(
          {axis_min_frequency(s), *bulk, 0.0, fmt::format("sweep run {}", s.id)});
    }
    for (auto& [key, sw] : sweeps) {
      for (auto& a : sw.amplitudes) {
        auto by_f = [](const DensityPoint& x, const DensityPoint& y) { return x.frequency_hz < y.frequency_hz; };
        std::sort(a.experiments.begin(), a.experiments.end(), by_f);
        std::sort(a.simulations.begin(), a.simulations.end(), by_f);
      }
      std::sort(sw.amplitudes.begin(), sw.amplitudes.end(),
                [](const AmplitudeSeries& x, const AmplitudeSeries& y) { return x.amplitude_m < y.amplitude_m; });
      if (!sw.amplitudes.empty()) data.sweeps.push_back(std::move(sw));
    }
    for (const auto& [id, p] : powders) {
      try {
        data.psds.push_back(psd_of(p));
      } catch (const InputError& e) {
        spdlog::warn("powder '{}': no PSD figure: {}", p.name, e.what());
      }
    }
  }
  load_calibration_data(conn, data);
  return data;
}

}  // namespace rigtwin::report
