// Predictions of vibration points without an experiment (see point_prediction.hpp).
#include "rigtwin/twin/point_prediction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/prediction.hpp"

namespace rigtwin::twin {

std::optional<LastReading> last_reading(const std::vector<db::SimulationRecord>& runs, ContainerCorrection c,
                                        const std::string& why) {
  if (runs.empty()) return std::nullopt;
  // The corrected reading where every run has one (as predict takes the correction only then),
  // else the raw Eq. 8 reading of each.
  auto has = [&](const char* key) {
    return std::all_of(runs.begin(), runs.end(), [&](const db::SimulationRecord& r) {
      const std::optional<double> v = r.result(key);
      return v && std::isfinite(*v);
    });
  };
  const char* key = c == ContainerCorrection::wall_layer && has(cContainerCorrectedResult) ? cContainerCorrectedResult
                                                                                             : "packing_density_bulk_eq8";
  if (!has(key)) return std::nullopt;
  double sum = 0.0;
  for (const db::SimulationRecord& r : runs) sum += *r.result(key);
  LastReading l;
  l.value = sum / static_cast<double>(runs.size());
  l.u = cFallbackPredictionU;
  l.note = fmt::format("no law fits ({}); the last reading {:.4f} with u {:.3f}", why, l.value, l.u);
  return l;
}

std::vector<PointPrediction> predict_points(db::Connection& conn, const TwinContext& ctx, const SettledBedHandle& bed,
                                            const TwinOptions& o, const std::vector<TwinRunRequest>& requests,
                                            double duration_s, const BatchOptions& batch) {
  std::vector<TwinRunOutcome> outcomes = run_batch(conn, ctx, bed, o, requests, batch);
  std::vector<PointPrediction> out;
  out.reserve(outcomes.size());
  for (TwinRunOutcome& r : outcomes) {
    if (r.reused) r.record = db::get_simulation(conn, r.simulation_id, true);  // with its series
    PointPrediction p;
    p.simulation_id = r.simulation_id;
    p.reused = r.reused;
    try {
      TwinPrediction tp = predict({r.record}, duration_s, std::nullopt, ctx.code_version, o.container_correction);
      store_prediction(conn, tp);
      p.value = tp.record.value;
      p.u = tp.record.u;
      p.prediction_id = tp.record.id;
      p.note = prediction_line(tp.record);
    } catch (const TwinError& e) {
      if (e.subject() != Subject::stop_rule) throw;
      const std::optional<LastReading> last = last_reading({r.record}, o.container_correction, e.message());
      if (!last) throw;
      p.value = last->value;
      p.u = last->u;
      p.fallback = true;
      p.note = last->note;
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace rigtwin::twin
