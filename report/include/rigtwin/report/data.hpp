#pragma once
// Plain data the experiment-vs-simulation report is rendered from (issue 5 "Report").
// Everything is SI (m, Hz, rad, s, packing density as a fraction); the renderer converts for
// display (mm, um). Optional parts that are absent render a short "not available: how to add
// it" note instead of an empty plot. Non-finite numbers are treated as "unknown" and never
// printed, so a half-filled ReportData still renders a clean page.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rigtwin::report {

/// A value with its standard uncertainty (GUM, k = 1). NaN uncertainty = not known.
struct Uncertain {
  double value = 0.0;
  double uncertainty = 0.0;
};

/// What the operator set on one axis' motor.
struct AxisSettings {
  double inverter_frequency_hz = 0.0;  ///< inverter output frequency
  double eccentric_setting = 0.0;      ///< eccentric block position (rig-specific scale, e.g. %)
};

/// The analysed vibration of the carrying table on one axis (Eq. 1: S = A sin(2 pi f t + phi)).
struct AxisMeasurement {
  Uncertain amplitude_m;
  Uncertain frequency_hz;
  Uncertain phase_rad;
};

struct AxisReport {
  char axis = 'z';  ///< 'x', 'y' or 'z'
  std::optional<AxisSettings> settings;
  std::optional<AxisMeasurement> measured;
  std::optional<double> motor_model_frequency_hz;  ///< Eq. 2 motor model, at the set inverter f
  std::optional<double> motor_model_slip;          ///< slip s in [0, 1)
};

/// Densities of the twin run linked to an experiment (Eq. 8 method on the simulated bed).
struct SimulatedDensities {
  std::optional<double> position_a;  ///< sampled at 5 mm (paper's A)
  std::optional<double> position_b;  ///< 14 mm
  std::optional<double> position_c;  ///< 23 mm
  std::optional<double> bulk;
  std::optional<double> run_time_s;  ///< wall time of the simulation
};

/// The twin's prediction for an experiment (issue 14): the replicas' Eq. 8 bulk density
/// extrapolated to the experiment's vibration duration, with its standard uncertainty.
struct TwinPredictionReport {
  std::int64_t id = 0;
  Uncertain value;
  double extrapolated_to_s = 0.0;
  std::string law;            ///< e.g. "stretched exp."
  int replicas = 0;
  bool converged = false;     ///< every replica settled before its cap
  std::int64_t particles = 0;
};

struct ExperimentReport {
  std::int64_t id = 0;
  std::string label;
  std::string powder;
  std::string container;
  std::vector<AxisReport> axes;
  std::optional<Uncertain> density_before;  ///< Eq. 8 before vibration
  std::optional<Uncertain> density_after;   ///< Eq. 8 after vibration
  std::optional<SimulatedDensities> simulated;
  std::optional<TwinPredictionReport> prediction;  ///< the latest stored
};

/// One point of a packing-density-vs-frequency curve.
struct DensityPoint {
  double frequency_hz = 0.0;
  double density = 0.0;
  double density_uncertainty = 0.0;  ///< Eq. 8 standard uncertainty; 0 or NaN = none drawn
  std::string label;                 ///< e.g. "experiment 12" or "sim 7", shown on hover
  bool prediction = false;           ///< a twin prediction (its u drawn as a band)
};

/// All points of one (nominal) amplitude: experiments as points, simulations as a line.
struct AmplitudeSeries {
  double amplitude_m = 0.0;
  std::vector<DensityPoint> experiments;
  std::vector<DensityPoint> simulations;
};

/// One figure like the paper's Fig. 7 / Fig. 8: one powder in one container, several
/// amplitudes, density against frequency. The Gamma figure (Fig. 9) is derived from it with
/// Eq. 17, Gamma = A (2 pi f)^2 / g.
struct DensitySweep {
  std::string name;    ///< e.g. "316L 30 um, container C50"
  std::string powder;  ///< shown in the caption
  std::vector<AmplitudeSeries> amplitudes;
};

/// A measured displacement series with its fitted sine S = A sin(2 pi f t + phi) + offset.
struct DisplacementTrace {
  std::string label;  ///< e.g. "experiment 12, top table"
  char axis = 'z';
  std::vector<double> t_s;
  std::vector<double> y_m;
  double fit_amplitude_m = 0.0;
  double fit_frequency_hz = 0.0;
  double fit_phase_rad = 0.0;
  double fit_offset_m = 0.0;
};

/// Sampled particle diameters against the model PSD. The model is given as a sampled pdf
/// (per metre of diameter); the renderer scales it to expected counts per histogram bin.
struct PsdComparison {
  std::string powder;
  std::string model_label;  ///< e.g. "Gaussian, mean 30 um, sd 6 um"
  std::vector<double> sample_diameters_m;
  std::vector<double> model_diameter_m;  ///< increasing
  std::vector<double> model_pdf_per_m;   ///< same length as model_diameter_m
};

/// One calibrated parameter (issue 15): its uniform prior and its posterior.
struct CalibrationParameterReport {
  std::string name, unit;
  double prior_lo = 0.0, prior_hi = 0.0;
  double mean = 0.0, sd = 0.0;
  double ci68_lo = 0.0, ci68_hi = 0.0, ci95_lo = 0.0, ci95_hi = 0.0;
};
/// An experiment the calibration was fitted to, against the calibrated twin.
struct CalibrationExperimentReport {
  std::int64_t experiment_id = 0;
  Uncertain measured, calibrated;
  double residual_z = 0.0;
};
struct CalibrationReport {
  std::int64_t id = 0;
  std::string powder;
  bool active = false;
  std::string created_at;
  int runs = 0;
  double surrogate_rmse = 0.0, surrogate_within_2sd = 0.0;  ///< leave-one-out check; NaN: unknown
  std::vector<CalibrationParameterReport> parameters;
  std::vector<CalibrationExperimentReport> experiments;
};
/// The twin's predicted density over an A x f box (an `optimize` series): the surrogate's mean
/// and sd on a grid, the runs it was fitted to, its optimum and the experiments' vibrations.
struct DensityMap {
  std::string name;               ///< e.g. "optimize iron30 in jar30"
  double a_lo_m = 0.0, a_hi_m = 0.0, f_lo_hz = 0.0, f_hi_hz = 0.0;
  int cells_a = 0, cells_f = 0;   ///< grid of cell centres, row-major: index ia * cells_f + jf
  std::vector<double> mean, sd;
  struct Mark {
    double amplitude_m = 0.0, frequency_hz = 0.0, density = 0.0, u = 0.0;
    std::string label;
  };
  std::vector<Mark> runs, experiments;
  std::optional<Mark> optimum;
};

struct ReportData {
  std::string title = "rigtwin report";
  std::string database_path;
  std::string generated_at;  ///< ISO 8601 UTC, filled by the caller
  std::string code_version;
  std::vector<ExperimentReport> experiments;
  std::vector<DensitySweep> sweeps;
  std::vector<DisplacementTrace> traces;
  std::vector<PsdComparison> psds;
  std::vector<CalibrationReport> calibrations;
  std::vector<DensityMap> density_maps;
};

}  // namespace rigtwin::report
