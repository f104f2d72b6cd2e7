// A stored calibration read back as its design (see calibrated_surrogate.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/predictions.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/twin/calibrated_surrogate.hpp"
#include "rigtwin/twin/vibration.hpp"

namespace rigtwin::twin {

CalibrationDesign calibration_design(db::Connection& conn, const db::CalibrationRecord& rec) {
  const auto fail = [&](const std::string& why) {
    return InputError("calibration", fmt::format("calibration {}: {}", rec.id, why));
  };
  const nlohmann::json summary = nlohmann::json::parse(rec.summary_json, nullptr, false);
  if (summary.is_discarded() || !summary.is_object() || !summary.contains("design") || !summary["design"].is_array()) {
    throw fail("its summary holds no design (theta points and their predictions)");
  }
  CalibrationDesign d;
  for (const db::CalibrationParameterRow& p : rec.parameters) {
    d.params.push_back({p.name, p.unit, p.prior_lo, p.prior_hi});
    d.posterior_mean.push_back(p.mean);
    d.posterior_sd.push_back(p.sd);
  }
  try {
    if (summary.contains("correlation")) d.correlation = summary["correlation"].get<std::vector<std::vector<double>>>();
    d.seed = summary.value("design_seed", std::uint64_t{1});
    d.condition_names = summary.value("condition_names", std::vector<std::string>{"amplitude_mm", "frequency_hz"});
    // Each experiment's condition as calibrate used it: stored since the live twin (issue 17),
    // recomputed from the sensor run for older records.
    std::vector<std::vector<double>> conditions;
    if (summary.contains("targets")) {
      for (const auto& t : summary["targets"]) conditions.push_back(t.at("condition").get<std::vector<double>>());
    }
    for (std::size_t j = 0; j < rec.experiments.size(); ++j) {
      const db::CalibrationExperimentRow& e = rec.experiments[j];
      CalibrationTarget t{e.experiment_id, e.measured, e.measured_u, {}};
      if (j < conditions.size()) {
        t.condition = conditions[j];
      } else {
        const MeasuredVibration mv = measured_vibration(conn, db::get_experiment(conn, e.experiment_id));
        const std::vector<TwinAxis> axes = mv.twin_axes();
        if (axes.empty()) throw fail(fmt::format("experiment {}'s sensor run shows no axis moving", e.experiment_id));
        const auto big = std::max_element(axes.begin(), axes.end(),
                                          [](const auto& x, const auto& y) { return x.amplitude_m < y.amplitude_m; });
        t.condition = {big->amplitude_m * 1e3, big->frequency_hz};
      }
      d.targets.push_back(std::move(t));
    }
    d.durations_s.assign(d.targets.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& row : summary["design"]) {
      d.thetas.push_back(row.at("theta").get<std::vector<double>>());
      std::vector<TargetPrediction> preds;
      std::size_t j = 0;
      for (const auto& p : row.at("predictions")) {
        TargetPrediction tp;
        tp.value = p.at("value").get<double>();
        tp.u = p.at("u").get<double>();
        tp.prediction_id = p.value("prediction_id", nlohmann::json()).is_number() ? p["prediction_id"].get<std::int64_t>() : 0;
        // The surrogate's noise is the run-to-run part of u (calibration.hpp, step 1).
        if (p.contains("u_random")) {
          tp.u_random = p["u_random"].get<double>();
        } else if (tp.prediction_id > 0) {
          const db::PredictionRecord r = db::get_prediction(conn, tp.prediction_id);
          tp.u_random = std::min(r.u, std::hypot(r.u_replicas, r.u_extrapolation));
          if (j < d.durations_s.size()) d.durations_s[j] = r.extrapolated_to_s;
        } else {
          tp.u_random = tp.u;  // a fallback reading: all of its u is its own
        }
        if (tp.prediction_id > 0 && j < d.durations_s.size() && std::isnan(d.durations_s[j])) {
          d.durations_s[j] = db::get_prediction(conn, tp.prediction_id).extrapolated_to_s;
        }
        preds.push_back(tp);
        ++j;
      }
      d.predictions.push_back(std::move(preds));
    }
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("its summary's design is malformed: ") + e.what());
  }
  return d;
}

}  // namespace rigtwin::twin
