#pragma once
// The twin's prediction for an experiment (issue 14; docs/twin.md "Converged, then
// extrapolated"): each replica's stroboscopic Eq. 8 series (run.hpp, cStrobeBulkSeries) is
// fitted by the compaction laws of model/compaction_law.hpp (Knight et al. 1995 inverse-log,
// Philippe & Bideau 2002 stretched exponential), the laws are weighed by AICc and the fit is
// extrapolated to the experiment's vibration duration (model averaging, Burnham & Anderson 2002
// Eq. 4.9). The replicas (independent beds) are then combined:
//   value        = mean of the replicas' extrapolated values,
//   u_replicas   = their standard deviation / sqrt(K)     (bed-to-bed scatter; 0 for K = 1),
//   u_extrapol.  = rms of the replicas' Eq. 4.9 u         (fit + choice of law, per replica),
//   u            = sqrt(u_replicas^2 + u_extrapolation^2).
// u_extrapolation is not divided by sqrt(K): its law-choice part is the same doubt for every
// replica (same law family, same span extrapolated) and does not average out, and Eq. 4.9 does
// not separate it from the random fit part, so the random part is counted twice: u is on the
// safe side. A replica whose series cannot be fitted (too few readings, no usable law) is left
// out of the value and named in the detail; none usable is a TwinError(stop_rule) naming why.
// Candidates: inverse-log, stretched exponential and the plain exponential (nested, 3
// parameters). A settled replica whose series no law fits (flat within its scatter: no
// curvature to identify an asymptote) is predicted by its plateau, law "plateau".
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/predictions.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/compaction_law.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

/// One replica's fit and extrapolation.
struct ReplicaFit {
  int replica = 0;
  std::int64_t simulation_id = 0;
  bool converged = false;                          ///< its run was ended by the stop rule
  std::vector<double> t_s, rho;                    ///< the readings fitted (NaN readings dropped)
  std::optional<model::CompactionSelection> selection;
  std::optional<model::CompactionPrediction> prediction;
  /// No law fits but the run settled (the stop rule ended it): the series is flat within its
  /// scatter, and its last two windows' mean is the value (prediction.cpp, settled_plateau).
  struct Plateau {
    double value = 0.0;
    double uncertainty = 0.0;
  };
  std::optional<Plateau> plateau;
  std::string failure;                             ///< why no law fits; empty when one does
};

/// The law name stored for a replica predicted by its settled plateau.
inline constexpr const char* cPlateauLaw = "plateau";

struct TwinPrediction {
  db::PredictionRecord record;   ///< as stored (id 0 until stored)
  std::vector<ReplicaFit> fits;  ///< in replica order
  bool reused = false;           ///< found stored (fits are then recomputed from the stored runs)
};

/// The readings of a run's strobe series, NaN dropped; the run must have been stored with series.
[[nodiscard]] std::pair<std::vector<double>, std::vector<double>> strobe_readings(const db::SimulationRecord& run);

/// Fits and combines. `runs` in replica order, each with its series. `duration_s` > 0 (the
/// experiment's vibration duration). Throws TwinError(duration) for a duration that is not > 0
/// and TwinError(stop_rule) when no replica can be fitted.
/// With ContainerCorrection::wall_layer (and every usable replica's run holding its
/// container_correction) the value is the raw prediction plus the replicas' mean correction, u
/// holds their standard error too, and raw_value keeps the uncorrected value.
[[nodiscard]] TwinPrediction predict(const std::vector<db::SimulationRecord>& runs, double duration_s,
                                     std::optional<std::int64_t> experiment_id, const std::string& code_version,
                                     ContainerCorrection inCorrection = ContainerCorrection::wall_layer);

/// Stores the prediction (one transaction) unless one with the same hash is stored; sets and
/// returns its id.
std::int64_t store_prediction(db::Connection& ioDb, TwinPrediction& ioPrediction);

/// "0.547 ± 0.006 at 30 s (stretched exp., 3 replicas, converged)".
[[nodiscard]] std::string prediction_line(const db::PredictionRecord& record);
/// "inverse log." / "stretched exp." / "exp." for a law name as stored.
[[nodiscard]] std::string law_label(const std::string& law_name);

}  // namespace rigtwin::twin
