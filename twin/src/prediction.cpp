// The twin's prediction from its replicas (see prediction.hpp).
#include "rigtwin/twin/prediction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <span>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/run.hpp"
#include "rigtwin/twin/size_error.hpp"
#include "run_record.hpp"

namespace rigtwin::twin {

namespace {

using detail::cNaN;


nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json fit_json(const model::CompactionFit& f) {
  nlohmann::json params = nlohmann::json::object();
  const auto names = model::parameter_names(f.law);
  for (Eigen::Index i = 0; i < f.params.size(); ++i) params[std::string(names[static_cast<std::size_t>(i)])] = number(f.params[i]);
  nlohmann::json cov = nlohmann::json::array();
  for (Eigen::Index i = 0; i < f.covariance.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < f.covariance.cols(); ++j) row.push_back(number(f.covariance(i, j)));
    cov.push_back(row);
  }
  return {{"law", std::string(model::law_name(f.law))}, {"parameters", params}, {"covariance", cov},
          {"ssr", number(f.ssr)}, {"n", f.n}, {"aicc", number(f.aicc)}, {"bic", number(f.bic)},
          {"converged", f.converged}, {"message", f.message}};
}

nlohmann::json replica_json(const ReplicaFit& r) {
  nlohmann::json j{{"readings", r.t_s.size()}, {"failure", r.failure}};
  if (r.selection) {
    nlohmann::json fits = nlohmann::json::array();
    for (std::size_t i = 0; i < r.selection->fits.size(); ++i) {
      nlohmann::json f = fit_json(r.selection->fits[i]);
      f["akaike_weight"] = number(r.selection->weights[i]);
      f["delta_aicc"] = number(r.selection->delta_aicc[i]);
      if (r.prediction && i < r.prediction->per_law.size()) {
        f["extrapolated"] = number(r.prediction->per_law[i].rho);
        f["extrapolated_u"] = number(r.prediction->per_law[i].u);
      }
      fits.push_back(f);
    }
    j["fits"] = fits;
  }
  if (r.prediction) {
    j["value"] = number(r.prediction->rho);
    j["u"] = number(r.prediction->u);
  } else if (r.plateau) {
    j["value"] = number(r.plateau->value);
    j["u"] = number(r.plateau->uncertainty);
    j["plateau"] = "settled series that no law fits: mean of the last two windows, u from its scatter and drift";
  }
  return j;
}

/// The candidates: the two laws of the literature and the plain exponential (the stretched one
/// with beta = 1, nested, 3 parameters), which a short series can still identify.
constexpr std::array<model::CompactionLaw, 3> cPredictionLaws{model::CompactionLaw::InverseLog,
                                                              model::CompactionLaw::StretchedExponential,
                                                              model::CompactionLaw::Exponential};

/// A settled series (the stop rule ended its run) that no law can be fitted to is flat within its
/// scatter: no curvature to identify an asymptote, so the last two windows' mean is the value.
/// u^2 = s^2 / (2W) + (m_new - m_old)^2: the mean's standard error and the drift the rule let
/// through, carried on unchanged to the target time (the creep of a log law beyond the run is
/// not in it; the detail says "plateau").
std::optional<ReplicaFit::Plateau> settled_plateau(const db::SimulationRecord& run, const std::vector<double>& rho) {
  const double w_cycles = run.result("settle_window_cycles").value_or(0.0);
  const auto w = static_cast<std::size_t>(w_cycles);
  if (w < 2 || rho.size() < 2 * w) return std::nullopt;
  const std::span<const double> last = std::span<const double>(rho).last(2 * w);
  const model::CompactionSettled c = model::compaction_settled(last, w, std::numeric_limits<double>::max());
  double mean = 0.0;
  for (const double x : last) mean += x / static_cast<double>(last.size());
  const double u = std::sqrt(c.scatter * c.scatter / static_cast<double>(last.size()) + c.mean_change * c.mean_change);
  return ReplicaFit::Plateau{mean, u};
}

}  // namespace

std::pair<std::vector<double>, std::vector<double>> strobe_readings(const db::SimulationRecord& run) {
  std::pair<std::vector<double>, std::vector<double>> out;
  for (const db::SimulationSeries& s : run.series) {
    if (s.name != cStrobeBulkSeries) continue;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (std::isfinite(s.values[i]) && s.t_s[i] > 0.0) {
        out.first.push_back(s.t_s[i]);
        out.second.push_back(s.values[i]);
      }
    }
  }
  return out;
}

std::string law_label(const std::string& law) {
  if (law == model::law_name(model::CompactionLaw::InverseLog)) return "inverse log.";
  if (law == model::law_name(model::CompactionLaw::StretchedExponential)) return "stretched exp.";
  if (law == model::law_name(model::CompactionLaw::Exponential)) return "exp.";
  if (law == cPlateauLaw) return "plateau";
  return law;
}

TwinPrediction predict(const std::vector<db::SimulationRecord>& runs, double duration_s,
                       std::optional<std::int64_t> experiment_id, const std::string& code_version,
                       ContainerCorrection inCorrection) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw TwinError(Subject::duration,
                    fmt::format("the prediction extrapolates to the experiment's vibration duration, which is not "
                                "stored (got {:g} s): give it with `rigtwin experiment add --duration-s` or --duration-s",
                                duration_s));
  }
  if (runs.empty()) throw TwinError(Subject::replicas, "no replica to predict from");
  TwinPrediction p;
  std::vector<std::string> hashes{"prediction", code_version, fmt::format("{:.17g}", duration_s)};
  std::map<std::string, int> law_votes;
  std::vector<double> values, us, corrections;
  bool all_converged = true;
  std::int64_t particles = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const db::SimulationRecord& run = runs[k];
    hashes.push_back(run.content_hash);
    particles = std::max(particles, run.particle_count);
    ReplicaFit f;
    f.replica = static_cast<int>(k);
    f.simulation_id = run.id;
    f.converged = run.result("converged").value_or(0.0) > 0.5;
    all_converged = all_converged && f.converged;
    std::tie(f.t_s, f.rho) = strobe_readings(run);
    try {
      model::CompactionSeries series;
      series.t_s = f.t_s;
      series.rho = f.rho;
      model::CompactionFitOptions fo;
      fo.starts = 5;
      fo.max_iterations = 1000;  // short flat series leave a shallow valley along the asymptote
      f.selection = model::select_compaction_law(series, cPredictionLaws, fo);
      f.prediction = model::predict_compaction(*f.selection, duration_s);
      if (!std::isfinite(f.prediction->rho) || !std::isfinite(f.prediction->u)) {
        f.failure = "the extrapolation is not finite";
        f.prediction.reset();
      }
    } catch (const InputError& e) {
      f.failure = fmt::format("{} readings: {}", f.t_s.size(), e.what());
    }
    if (!f.prediction && f.converged) f.plateau = settled_plateau(run, f.rho);
    if (f.prediction || f.plateau) corrections.push_back(run.result(cContainerCorrectionResult).value_or(cNaN));
    if (f.prediction) {
      values.push_back(f.prediction->rho);
      us.push_back(f.prediction->u);
      ++law_votes[std::string(model::law_name(f.selection->fits[f.prediction->selected].law))];
    } else if (f.plateau) {
      values.push_back(f.plateau->value);
      us.push_back(f.plateau->uncertainty);
      ++law_votes[cPlateauLaw];
    }
    p.fits.push_back(std::move(f));
  }
  if (values.empty()) {
    throw TwinError(Subject::stop_rule,
                    fmt::format("no replica's stroboscopic series could be fitted ({}); vibrate longer (--cycles, "
                                "--max-vibration-s)",
                                p.fits.front().failure));
  }
  const double n = static_cast<double>(values.size());
  double mean = 0.0, u2 = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    mean += values[i] / n;
    u2 += us[i] * us[i] / n;
  }
  double var = 0.0;
  for (const double v : values) var += (v - mean) * (v - mean);
  const double u_rep = values.size() > 1 ? std::sqrt(var / (n - 1.0) / n) : 0.0;
  const double u_ext = std::sqrt(u2);
  // The container correction (run.cpp, model/wall_layer.hpp): each usable replica's, from its bed
  // after the rest; their mean shifts the prediction and their standard error joins u.
  const bool correct = inCorrection == ContainerCorrection::wall_layer &&
                       std::all_of(corrections.begin(), corrections.end(), [](double c) { return std::isfinite(c); });
  double c_mean = 0.0, c_var = 0.0;
  for (const double c : corrections) c_mean += c / n;
  for (const double c : corrections) c_var += (c - c_mean) * (c - c_mean);
  const double u_corr_replicas = correct && corrections.size() > 1 ? std::sqrt(c_var / (n - 1.0) / n) : 0.0;
  const double u_corr = correct ? std::hypot(u_corr_replicas, cWallLayerModelU) : 0.0;
  hashes.push_back(correct ? "wall_layer" : "none");

  db::PredictionRecord& r = p.record;
  r.experiment_id = experiment_id;
  std::string joined;
  for (const auto& h : hashes) joined += h + "\n";
  r.content_hash = db::content_hash({joined});
  r.code_version = code_version;
  r.extrapolated_to_s = duration_s;
  r.raw_value = mean;
  r.value = correct ? mean + c_mean : mean;
  r.correction = correct ? "wall_layer" : "none";
  r.u_replicas = u_rep;
  r.u_extrapolation = u_ext;
  // The finite-size error of a bed of this many particles (size_error.hpp): stored with its u and
  // taken into u, the value not shifted.
  const SizeError size = size_error(particles, correct ? cSizeLawCorrected : cSizeLawRaw);
  r.size_error = size.value;
  r.size_error_u = size.u;
  r.u_size = size.u_size;
  r.u = std::sqrt(u_rep * u_rep + u_ext * u_ext + u_corr * u_corr + size.u_size * size.u_size);
  r.law = std::max_element(law_votes.begin(), law_votes.end(), [](const auto& a, const auto& b) {
            return a.second < b.second;
          })->first;
  r.replicas = static_cast<int>(runs.size());
  r.particles = particles;
  r.converged = all_converged;
  nlohmann::json detail{
      {"usable_replicas", values.size()},
      {"u_contains", "u^2 = u_replicas^2 + u_extrapolation^2 + u_correction^2 + u_size^2: u_replicas = sd of the "
                     "replicas' values / sqrt(K); u_extrapolation = rms of the replicas' model-averaged u (Burnham & "
                     "Anderson 2002 Eq. 4.9: fit and choice of law); u_correction = sd of the replicas' container "
                     "corrections / sqrt(K) combined with the layer model's own u (0.010, its largest miss between "
                     "simulated containers), 0 without the correction; u_size = sqrt(size_error^2 + size_error_u^2), "
                     "the finite-size error c N^(-1/3) measured by bench/twin_size_study.py (docs/twin_size.json)"},
      {"size_law", {{"c", correct ? cSizeLawCorrected.c : cSizeLawRaw.c},
                    {"c_u", correct ? cSizeLawCorrected.c_u : cSizeLawRaw.c_u},
                    {"of", correct ? "the value corrected to the real container" : "the twin's raw reading"},
                    {"source", "bench/twin_size_study.py, docs/twin_size.json (demo experiment 5)"}}},
      {"correction", r.correction},
      {"container_correction", correct ? nlohmann::json(c_mean) : nlohmann::json(nullptr)},
      {"u_correction", u_corr},
      {"replica_corrections", corrections},
      {"strobe", "Eq. 8 bulk density once per cycle at the upward zero crossing of the reference axis"},
      {"replicas_single", values.size() == 1}};
  nlohmann::json per = nlohmann::json::array();
  for (const ReplicaFit& f : p.fits) per.push_back(replica_json(f));
  detail["replica_fits"] = per;
  r.detail_json = detail.dump();
  for (const ReplicaFit& f : p.fits) {
    db::PredictionReplica x;
    x.replica = f.replica;
    if (f.simulation_id > 0) x.simulation_id = f.simulation_id;
    x.value = f.prediction ? f.prediction->rho : f.plateau ? f.plateau->value : cNaN;
    x.u = f.prediction ? f.prediction->u : f.plateau ? f.plateau->uncertainty : cNaN;
    x.law = f.prediction ? std::string(model::law_name(f.selection->fits[f.prediction->selected].law))
                         : f.plateau ? std::string(cPlateauLaw) : std::string();
    x.converged = f.converged;
    x.fit_json = replica_json(f).dump();
    r.replica_rows.push_back(std::move(x));
  }
  return p;
}

std::int64_t store_prediction(db::Connection& conn, TwinPrediction& p) {
  if (const auto id = db::find_prediction_by_hash(conn, p.record.content_hash)) {
    p.record.id = *id;
    p.reused = true;
    return *id;
  }
  p.record.id = db::insert_prediction(conn, p.record);
  return p.record.id;
}

std::string prediction_line(const db::PredictionRecord& r) {
  const std::string corrected =
      r.correction == "wall_layer" ? fmt::format(", in the real container; {:.3f} in the twin's", r.raw_value) : std::string();
  const std::string size =
      std::isfinite(r.size_error) ? fmt::format(" (size error {:+.3f} in u)", r.size_error) : std::string();
  return fmt::format("ρ = {:.3f} ± {:.3f} at {:g} s ({}, {} replica{}, {}, {} particles{}{})", r.value, r.u,
                     r.extrapolated_to_s, law_label(r.law), r.replicas, r.replicas == 1 ? "" : "s",
                     r.converged ? "converged" : "not converged", r.particles, size, corrected);
}

}  // namespace rigtwin::twin
