// Calibrations and density maps for the report (see calibration_query.hpp).
#include "calibration_query.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "rigtwin/db/calibrations.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/twin/bayes_opt.hpp"
#include "rigtwin/twin/gaussian_process.hpp"
#include "rigtwin/twin/point_prediction.hpp"

namespace rigtwin::report {

namespace {

constexpr double cMapNaN = std::numeric_limits<double>::quiet_NaN();

CalibrationReport calibration_report(const db::CalibrationRecord& r, const std::string& powder) {
  CalibrationReport c;
  c.id = r.id;
  c.powder = powder;
  c.active = r.active;
  c.created_at = r.created_at;
  c.surrogate_rmse = cMapNaN;
  c.surrogate_within_2sd = cMapNaN;
  for (const auto& p : r.parameters) {
    c.parameters.push_back({p.name, p.unit, p.prior_lo, p.prior_hi, p.mean, p.sd, p.ci68_lo, p.ci68_hi, p.ci95_lo,
                            p.ci95_hi});
  }
  for (const auto& e : r.experiments) {
    c.experiments.push_back({e.experiment_id, {e.measured, e.measured_u}, {e.calibrated, e.calibrated_u}, e.residual_z});
  }
  const nlohmann::json j = nlohmann::json::parse(r.summary_json, nullptr, false);
  if (!j.is_discarded()) {
    c.runs = j.value("runs", 0);
    if (j.contains("surrogate_check")) {
      c.surrogate_rmse = j["surrogate_check"].value("rmse", cMapNaN);
      c.surrogate_within_2sd = j["surrogate_check"].value("fraction_within_2sd", cMapNaN);
    }
  }
  return c;
}

/// The prediction stored for a run without an experiment (optimize's), or the run's last reading.
std::optional<twin::Evaluation> run_prediction(db::Connection& conn, const db::SimulationRecord& s) {
  db::Statement st = conn.prepare(
      "SELECT p.value, p.u FROM twin_predictions p JOIN twin_prediction_replicas r ON r.prediction_id = p.id "
      "WHERE r.simulation_id = ? AND p.experiment_id IS NULL AND p.value IS NOT NULL ORDER BY p.id DESC LIMIT 1");
  st.bind(1, s.id);
  if (st.step()) return twin::Evaluation{st.column_double(0), st.column_double(1)};
  if (const auto l = twin::last_reading({s}, twin::ContainerCorrection::wall_layer, "")) {
    return twin::Evaluation{l->value, l->u};
  }
  return std::nullopt;
}

double largest_amplitude_m(const std::vector<db::SimulationAxisMotion>& m) {
  double a = 0.0;
  for (const auto& x : m) a = std::max(a, x.amplitude_m);
  return a;
}
double frequency_of_largest_hz(const std::vector<db::SimulationAxisMotion>& m) {
  const auto it = std::max_element(m.begin(), m.end(), [](const auto& x, const auto& y) { return x.amplitude_m < y.amplitude_m; });
  return it == m.end() ? 0.0 : it->frequency_hz;
}

std::optional<DensityMap> density_map(db::Connection& conn, const std::string& name,
                                      const std::vector<db::SimulationRecord>& sims, const ReportData& data) {
  DensityMap m;
  m.name = name;
  std::vector<std::array<double, 4>> pts;  // A, f, value, u
  for (const auto& s : sims) {
    const auto e = run_prediction(conn, s);
    if (!e || s.motion.empty()) continue;
    pts.push_back({largest_amplitude_m(s.motion), frequency_of_largest_hz(s.motion), e->value, e->u});
    m.runs.push_back({pts.back()[0], pts.back()[1], e->value, e->u, fmt::format("run {}", s.id)});
  }
  if (pts.size() < 3) return std::nullopt;
  m.a_lo_m = m.a_hi_m = pts[0][0];
  m.f_lo_hz = m.f_hi_hz = pts[0][1];
  for (const auto& p : pts) {
    m.a_lo_m = std::min(m.a_lo_m, p[0]);
    m.a_hi_m = std::max(m.a_hi_m, p[0]);
    m.f_lo_hz = std::min(m.f_lo_hz, p[1]);
    m.f_hi_hz = std::max(m.f_hi_hz, p[1]);
  }
  if (!(m.a_hi_m > m.a_lo_m) || !(m.f_hi_hz > m.f_lo_hz)) return std::nullopt;
  Eigen::MatrixXd x(static_cast<Eigen::Index>(pts.size()), 2);
  Eigen::VectorXd y(x.rows()), noise(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const auto& p = pts[static_cast<std::size_t>(i)];
    x(i, 0) = (p[0] - m.a_lo_m) / (m.a_hi_m - m.a_lo_m);
    x(i, 1) = (p[1] - m.f_lo_hz) / (m.f_hi_hz - m.f_lo_hz);
    y[i] = p[2];
    noise[i] = p[3] * p[3];
  }
  try {
    const twin::GaussianProcess gp = twin::GaussianProcess::fit(x, y, noise);
    m.cells_a = m.cells_f = cDensityMapCells;
    for (int ia = 0; ia < m.cells_a; ++ia) {
      for (int jf = 0; jf < m.cells_f; ++jf) {
        Eigen::VectorXd z(2);
        z << (ia + 0.5) / m.cells_a, (jf + 0.5) / m.cells_f;
        const twin::GpPoint g = gp.predict(z);
        m.mean.push_back(g.mean);
        m.sd.push_back(std::sqrt(std::max(g.var, 0.0)));
      }
    }
    const twin::SurrogateMaximum best = twin::posterior_mean_maximum(gp);
    m.optimum = DensityMap::Mark{m.a_lo_m + best.x[0] * (m.a_hi_m - m.a_lo_m),
                                 m.f_lo_hz + best.x[1] * (m.f_hi_hz - m.f_lo_hz), best.mean, best.sd, "optimum"};
  } catch (const std::exception& e) {
    spdlog::warn("report: no density map for '{}': {}", name, e.what());
    return std::nullopt;
  }
  // The experiments of this powder in this container, at their measured vibration.
  const auto& s0 = sims.front();
  for (const db::Experiment& e : db::list_experiments(conn)) {
    if (!s0.powder_id || !s0.container_id || e.powder_id != *s0.powder_id || e.container_id != *s0.container_id) continue;
    for (const ExperimentReport& er : data.experiments) {
      if (er.id != e.id || !er.density_after) continue;
      double a = 0.0, f = 0.0;
      for (const AxisReport& ax : er.axes) {
        if (ax.measured && ax.measured->amplitude_m.value > a) {
          a = ax.measured->amplitude_m.value;
          f = ax.measured->frequency_hz.value;
        }
      }
      if (a > 0.0) {
        m.experiments.push_back({a, f, er.density_after->value, er.density_after->uncertainty,
                                 fmt::format("experiment {}", e.id)});
      }
    }
  }
  return m;
}

}  // namespace

void load_calibration_data(db::Connection& conn, ReportData& data) {
  std::map<std::int64_t, std::string> powder_names;
  for (const db::Powder& p : db::list_powders(conn)) powder_names[p.id] = p.name;
  for (const db::CalibrationRecord& r : db::list_calibrations(conn)) {
    data.calibrations.push_back(calibration_report(r, powder_names[r.powder_id]));
  }
  db::SimulationFilter f;
  f.kind = db::SimulationKind::sweep;
  std::map<std::string, std::vector<db::SimulationRecord>> by_series;
  for (db::SimulationRecord& s : db::list_simulations(conn, f)) {
    if (s.series_name.rfind(cOptimizeSeriesPrefix, 0) == 0) by_series[s.series_name].push_back(std::move(s));
  }
  for (const auto& [name, sims] : by_series) {
    if (auto m = density_map(conn, name, sims, data)) data.density_maps.push_back(std::move(*m));
  }
}

}  // namespace rigtwin::report
