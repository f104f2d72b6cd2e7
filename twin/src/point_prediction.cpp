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

std::vector<PointPrediction> predict_points(db::Connection& conn, const TwinContext& ctx,
                                            const std::vector<SettledBedHandle>& beds, const TwinOptions& o,
                                            const std::vector<TwinRunRequest>& requests, double duration_s,
                                            const BatchOptions& batch) {
  std::vector<BatchRun> items;
  for (const TwinRunRequest& q : requests) {
    for (const SettledBedHandle& b : beds) items.push_back({&b, q});
  }
  std::vector<TwinRunOutcome> outcomes = run_batch(conn, ctx, o, items, batch);
  std::vector<PointPrediction> out;
  out.reserve(requests.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    std::vector<db::SimulationRecord> records;
    PointPrediction p;
    p.reused = true;
    for (std::size_t r = 0; r < beds.size(); ++r, ++k) {
      TwinRunOutcome& run = outcomes[k];
      if (run.reused) run.record = db::get_simulation(conn, run.simulation_id, true);  // with its series
      if (r == 0) p.simulation_id = run.simulation_id;
      p.reused = p.reused && run.reused;
      records.push_back(run.record);
    }
    try {
      TwinPrediction tp = predict(records, duration_s, std::nullopt, ctx.code_version, o.container_correction);
      store_prediction(conn, tp);
      p.value = tp.record.value;
      p.u = tp.record.u;
      p.u_random = std::min(p.u, std::hypot(tp.record.u_replicas, tp.record.u_extrapolation));
      p.prediction_id = tp.record.id;
      p.note = prediction_line(tp.record);
    } catch (const TwinError& e) {
      if (e.subject() != Subject::stop_rule) throw;
      const std::optional<LastReading> last = last_reading(records, o.container_correction, e.message());
      if (!last) throw;
      p.value = last->value;
      p.u = last->u;
      p.u_random = last->u;
      p.fallback = true;
      p.note = last->note;
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<PointPrediction> predict_points(db::Connection& conn, const TwinContext& ctx, const SettledBedHandle& bed,
                                            const TwinOptions& o, const std::vector<TwinRunRequest>& requests,
                                            double duration_s, const BatchOptions& batch) {
  return predict_points(conn, ctx, std::vector<SettledBedHandle>{bed}, o, requests, duration_s, batch);
}

}  // namespace rigtwin::twin
