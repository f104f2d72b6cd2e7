// Schema migrations (declared in schema.hpp; docs/schema.md describes every column). Units are
// in every column name.
#include "rigtwin/db/schema.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string_view>

#include "rigtwin/model/error.hpp"

namespace rigtwin::db {

namespace {

// Migration i (0-based) takes user_version i to i + 1. Append only: never edit a released step.
constexpr std::array<std::string_view, 11> cMigrations = {
    // 0 -> 1: the experiment store (issue 2).
    R"sql(
CREATE TABLE rigs (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  protocol_height_count INTEGER NOT NULL DEFAULT 10 CHECK (protocol_height_count >= 1),
  table_count INTEGER NOT NULL DEFAULT 3 CHECK (table_count >= 1),
  note TEXT NOT NULL DEFAULT ''
);
CREATE TABLE rig_motors (
  rig_id INTEGER NOT NULL REFERENCES rigs(id) ON DELETE CASCADE,
  axis TEXT NOT NULL CHECK (axis IN ('x', 'y', 'z')),
  rated_speed_rpm REAL NOT NULL CHECK (rated_speed_rpm > 0),
  rated_frequency_hz REAL NOT NULL CHECK (rated_frequency_hz > 0),
  note TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (rig_id, axis)
);
CREATE TABLE eccentric_calibration (
  rig_id INTEGER NOT NULL REFERENCES rigs(id) ON DELETE CASCADE,
  axis TEXT NOT NULL CHECK (axis IN ('x', 'y', 'z')),
  setting REAL NOT NULL,
  amplitude_m REAL NOT NULL CHECK (amplitude_m >= 0),
  reference_load_kg REAL NOT NULL CHECK (reference_load_kg >= 0),
  PRIMARY KEY (rig_id, axis, setting)
);
CREATE TABLE powders (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  material_key TEXT NOT NULL,
  particle_density_kg_m3 REAL NOT NULL CHECK (particle_density_kg_m3 > 0),
  particle_density_uncertainty_kg_m3 REAL NOT NULL DEFAULT 0
    CHECK (particle_density_uncertainty_kg_m3 >= 0),
  psd_kind TEXT NOT NULL CHECK (psd_kind IN ('mono', 'gaussian', 'lognormal', 'measured')),
  psd_diameter_m REAL CHECK (psd_diameter_m > 0),
  psd_mean_m REAL CHECK (psd_mean_m > 0),
  psd_std_m REAL CHECK (psd_std_m >= 0),
  psd_geometric_mean_m REAL CHECK (psd_geometric_mean_m > 0),
  psd_geometric_std REAL CHECK (psd_geometric_std > 1),
  note TEXT NOT NULL DEFAULT '',
  CHECK ((psd_kind = 'mono' AND psd_diameter_m IS NOT NULL)
      OR (psd_kind = 'gaussian' AND psd_mean_m IS NOT NULL AND psd_std_m IS NOT NULL)
      OR (psd_kind = 'lognormal' AND psd_geometric_mean_m IS NOT NULL AND psd_geometric_std IS NOT NULL)
      OR psd_kind = 'measured')
);
CREATE TABLE powder_psd_points (
  powder_id INTEGER NOT NULL REFERENCES powders(id) ON DELETE CASCADE,
  diameter_m REAL NOT NULL CHECK (diameter_m > 0),
  cumulative_percent REAL NOT NULL CHECK (cumulative_percent BETWEEN 0 AND 100),
  PRIMARY KEY (powder_id, diameter_m)
);
CREATE TABLE containers (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  inner_diameter_m REAL NOT NULL CHECK (inner_diameter_m > 0),
  height_m REAL NOT NULL CHECK (height_m > 0),
  diameter_tolerance_m REAL NOT NULL DEFAULT 0 CHECK (diameter_tolerance_m >= 0),
  note TEXT NOT NULL DEFAULT ''
);
CREATE TABLE experiments (
  id INTEGER PRIMARY KEY,
  rig_id INTEGER NOT NULL REFERENCES rigs(id),
  powder_id INTEGER NOT NULL REFERENCES powders(id),
  container_id INTEGER NOT NULL REFERENCES containers(id),
  powder_mass_kg REAL NOT NULL CHECK (powder_mass_kg > 0),
  balance_resolution_kg REAL NOT NULL CHECK (balance_resolution_kg >= 0),
  inverter_frequency_x_hz REAL NOT NULL DEFAULT 0 CHECK (inverter_frequency_x_hz >= 0),
  inverter_frequency_y_hz REAL NOT NULL DEFAULT 0 CHECK (inverter_frequency_y_hz >= 0),
  inverter_frequency_z_hz REAL NOT NULL DEFAULT 0 CHECK (inverter_frequency_z_hz >= 0),
  eccentric_setting_x REAL NOT NULL DEFAULT 0,
  eccentric_setting_y REAL NOT NULL DEFAULT 0,
  eccentric_setting_z REAL NOT NULL DEFAULT 0,
  vibration_duration_s REAL NOT NULL CHECK (vibration_duration_s >= 0),
  carrying_table TEXT NOT NULL CHECK (carrying_table IN ('top', 'middle', 'bottom')),
  operator TEXT NOT NULL DEFAULT '',
  note TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL
);
CREATE INDEX experiments_by_powder ON experiments(powder_id);
CREATE TABLE height_readings (
  experiment_id INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  phase TEXT NOT NULL CHECK (phase IN ('before', 'after')),
  point_index INTEGER NOT NULL CHECK (point_index >= 0),
  height_m REAL NOT NULL CHECK (height_m > 0),
  PRIMARY KEY (experiment_id, phase, point_index)
);
CREATE TABLE experiment_densities (
  experiment_id INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  phase TEXT NOT NULL CHECK (phase IN ('before', 'after')),
  packing_density REAL NOT NULL,
  standard_uncertainty REAL NOT NULL,
  bulk_density_kg_m3 REAL NOT NULL,
  mean_height_m REAL NOT NULL,
  height_std_m REAL NOT NULL,
  container_volume_m3 REAL NOT NULL,
  rel_u_height REAL NOT NULL,
  rel_u_mass REAL NOT NULL,
  rel_u_diameter REAL NOT NULL,
  rel_u_particle_density REAL NOT NULL,
  PRIMARY KEY (experiment_id, phase)
);
)sql",
    // 1 -> 2: sensor runs (issue 4). Samples: one row per (run, append order), the channel values
    // packed as little-endian doubles; WITHOUT ROWID keeps it one B-tree (see docs/schema.md).
    R"sql(
CREATE TABLE sensor_runs (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  source_uri TEXT NOT NULL,
  channels TEXT NOT NULL CHECK (length(channels) > 0),
  tick_resolution_s REAL NOT NULL CHECK (tick_resolution_s > 0),
  status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'aborted')),
  started_at TEXT NOT NULL,
  ended_at TEXT,
  metadata_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(metadata_json))
);
CREATE TABLE sensor_samples (
  run_id INTEGER NOT NULL REFERENCES sensor_runs(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  tick INTEGER NOT NULL,
  values_le BLOB NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE sensor_quarantine (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES sensor_runs(id) ON DELETE CASCADE,
  line_number INTEGER NOT NULL,
  raw TEXT NOT NULL,
  reason TEXT NOT NULL
);
CREATE INDEX sensor_quarantine_by_run ON sensor_quarantine(run_id);
CREATE TABLE sensor_events (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES sensor_runs(id) ON DELETE CASCADE,
  tick INTEGER NOT NULL,
  kind TEXT NOT NULL CHECK (length(kind) > 0),
  detail TEXT NOT NULL DEFAULT ''
);
CREATE INDEX sensor_events_by_run ON sensor_events(run_id);
)sql",
    // 2 -> 3: simulations (issue 5 fills them).
    R"sql(
CREATE TABLE simulations (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  scene_text TEXT NOT NULL,
  code_version TEXT NOT NULL,
  seed INTEGER NOT NULL,
  threads INTEGER NOT NULL CHECK (threads >= 1),
  dt_s REAL NOT NULL CHECK (dt_s > 0),
  wall_s REAL CHECK (wall_s >= 0),
  physics_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(physics_json)),
  status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'failed', 'aborted')),
  created_at TEXT NOT NULL
);
CREATE TABLE simulation_results (
  simulation_id INTEGER NOT NULL REFERENCES simulations(id) ON DELETE CASCADE,
  key TEXT NOT NULL,
  value REAL,
  unit TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (simulation_id, key)
);
CREATE TABLE simulation_series (
  simulation_id INTEGER NOT NULL REFERENCES simulations(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  t_s REAL NOT NULL,
  value REAL
);
CREATE INDEX simulation_series_by_name ON simulation_series(simulation_id, name, t_s);
)sql",
    // 3 -> 4: who records a run (issue 7). Liveness itself is a kernel lock on byte `id` of the
    // "<db>-live" file (run_liveness.hpp); these columns only tell a person which process on which
    // host holds it and when it last committed.
    R"sql(
ALTER TABLE sensor_runs ADD COLUMN recorder_pid INTEGER;
ALTER TABLE sensor_runs ADD COLUMN recorder_host TEXT;
ALTER TABLE sensor_runs ADD COLUMN last_commit_at TEXT;
)sql",
    // 4 -> 5: what a twin run needs beyond v3 (issue 5): the content hash that makes runs
    // reusable (scene text + code version + what the run is for), its kind and sweep name, the
    // powder and container it models, the vibration per axis it was driven with, its output
    // folder (VTK), and the settled beds (checkpoints) reused by every run of a powder+container.
    R"sql(
ALTER TABLE simulations ADD COLUMN content_hash TEXT;
ALTER TABLE simulations ADD COLUMN kind TEXT NOT NULL DEFAULT 'twin'
  CHECK (kind IN ('settle', 'twin', 'sweep'));
ALTER TABLE simulations ADD COLUMN series_name TEXT NOT NULL DEFAULT '';
ALTER TABLE simulations ADD COLUMN powder_id INTEGER REFERENCES powders(id) ON DELETE SET NULL;
ALTER TABLE simulations ADD COLUMN container_id INTEGER REFERENCES containers(id) ON DELETE SET NULL;
ALTER TABLE simulations ADD COLUMN particle_count INTEGER NOT NULL DEFAULT 0 CHECK (particle_count >= 0);
ALTER TABLE simulations ADD COLUMN output_dir TEXT NOT NULL DEFAULT '';
CREATE UNIQUE INDEX simulations_by_hash ON simulations(content_hash) WHERE content_hash IS NOT NULL;
CREATE INDEX simulations_by_experiment ON simulations(experiment_id);
CREATE INDEX simulations_by_series ON simulations(series_name, powder_id, container_id);
CREATE TABLE simulation_motion (
  simulation_id INTEGER NOT NULL REFERENCES simulations(id) ON DELETE CASCADE,
  axis TEXT NOT NULL CHECK (axis IN ('x', 'y', 'z')),
  amplitude_m REAL NOT NULL CHECK (amplitude_m >= 0),
  frequency_hz REAL NOT NULL CHECK (frequency_hz > 0),
  phase_rad REAL NOT NULL DEFAULT 0,
  PRIMARY KEY (simulation_id, axis)
);
CREATE TABLE settled_beds (
  id INTEGER PRIMARY KEY,
  scene_hash TEXT NOT NULL UNIQUE,
  powder_id INTEGER REFERENCES powders(id) ON DELETE CASCADE,
  container_id INTEGER REFERENCES containers(id) ON DELETE CASCADE,
  simulation_id INTEGER REFERENCES simulations(id) ON DELETE SET NULL,
  checkpoint_path TEXT NOT NULL CHECK (length(checkpoint_path) > 0),
  checkpoint_hash TEXT NOT NULL,
  checkpoint_bytes INTEGER NOT NULL CHECK (checkpoint_bytes > 0),
  particle_count INTEGER NOT NULL CHECK (particle_count > 0),
  created_at TEXT NOT NULL
);
)sql",
    // 5 -> 6: the twin's predictions (issue 14): one row per prediction of an experiment (the
    // replicas' extrapolations combined, with the uncertainty and what it holds), one row per
    // replica with its fitted compaction law (parameters and covariance as JSON).
    R"sql(
CREATE TABLE twin_predictions (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE CASCADE,
  content_hash TEXT NOT NULL UNIQUE,
  code_version TEXT NOT NULL,
  created_at TEXT NOT NULL,
  quantity TEXT NOT NULL CHECK (length(quantity) > 0),
  extrapolated_to_s REAL NOT NULL CHECK (extrapolated_to_s > 0),
  value REAL,
  u REAL CHECK (u >= 0),
  u_replicas REAL CHECK (u_replicas >= 0),
  u_extrapolation REAL CHECK (u_extrapolation >= 0),
  raw_value REAL,
  correction TEXT NOT NULL DEFAULT 'none',
  law TEXT NOT NULL,
  replicas INTEGER NOT NULL CHECK (replicas >= 1),
  particles INTEGER NOT NULL CHECK (particles >= 0),
  converged INTEGER NOT NULL CHECK (converged IN (0, 1)),
  detail_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(detail_json))
);
CREATE INDEX twin_predictions_by_experiment ON twin_predictions(experiment_id);
CREATE TABLE twin_prediction_replicas (
  prediction_id INTEGER NOT NULL REFERENCES twin_predictions(id) ON DELETE CASCADE,
  replica INTEGER NOT NULL CHECK (replica >= 0),
  simulation_id INTEGER REFERENCES simulations(id) ON DELETE SET NULL,
  value REAL,
  u REAL CHECK (u >= 0),
  law TEXT NOT NULL,
  converged INTEGER NOT NULL CHECK (converged IN (0, 1)),
  fit_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(fit_json)),
  PRIMARY KEY (prediction_id, replica)
);
)sql",
    // 6 -> 7: the prediction's finite-size error (issue 14 "Error bars from replicas and size"):
    // the bias the size study measured for a bed of its particle count (rho(N) - rho_inf, the
    // value's own kind: corrected or raw), its u, and the u it adds to the prediction's u. NULL on
    // rows written before: their size error was not estimated.
    R"sql(
ALTER TABLE twin_predictions ADD COLUMN size_error REAL;
ALTER TABLE twin_predictions ADD COLUMN size_error_u REAL CHECK (size_error_u >= 0);
ALTER TABLE twin_predictions ADD COLUMN u_size REAL CHECK (u_size >= 0);
)sql",
    // 7 -> 8: the twin's calibrations (issue 15 "Calibrate the twin"): the posterior of the
    // contact parameters fitted to a powder's experiments, the fit of each experiment and the
    // predictions used; at most one active calibration per powder (the partial unique index).
    R"sql(
CREATE TABLE twin_calibrations (
  id INTEGER PRIMARY KEY,
  powder_id INTEGER NOT NULL REFERENCES powders(id),
  created_at TEXT NOT NULL,
  code_version TEXT NOT NULL CHECK (length(code_version) > 0),
  status TEXT NOT NULL CHECK (status IN ('complete', 'budget')),
  active INTEGER NOT NULL DEFAULT 0 CHECK (active IN (0, 1)),
  summary_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(summary_json))
);
CREATE UNIQUE INDEX twin_calibrations_one_active ON twin_calibrations(powder_id) WHERE active = 1;
CREATE TABLE twin_calibration_parameters (
  calibration_id INTEGER NOT NULL REFERENCES twin_calibrations(id) ON DELETE CASCADE,
  name TEXT NOT NULL CHECK (name IN ('friction', 'rolling_friction', 'surface_energy', 'restitution')),
  unit TEXT NOT NULL,
  prior_lo REAL NOT NULL,
  prior_hi REAL NOT NULL CHECK (prior_hi > prior_lo),
  mean REAL NOT NULL,
  sd REAL NOT NULL CHECK (sd >= 0),
  ci68_lo REAL NOT NULL, ci68_hi REAL NOT NULL,
  ci95_lo REAL NOT NULL, ci95_hi REAL NOT NULL,
  PRIMARY KEY (calibration_id, name)
);
CREATE TABLE twin_calibration_experiments (
  calibration_id INTEGER NOT NULL REFERENCES twin_calibrations(id) ON DELETE CASCADE,
  experiment_id INTEGER NOT NULL REFERENCES experiments(id),
  measured REAL NOT NULL,
  measured_u REAL NOT NULL CHECK (measured_u >= 0),
  calibrated REAL NOT NULL,
  calibrated_u REAL NOT NULL CHECK (calibrated_u >= 0),
  residual_z REAL NOT NULL,
  PRIMARY KEY (calibration_id, experiment_id)
);
CREATE TABLE twin_calibration_predictions (
  calibration_id INTEGER NOT NULL REFERENCES twin_calibrations(id) ON DELETE CASCADE,
  prediction_id INTEGER NOT NULL REFERENCES twin_predictions(id),
  PRIMARY KEY (calibration_id, prediction_id)
);
)sql",
    // 8 -> 9: the lab's daily work (issue 18): which sheet row each imported experiment came from
    // (its row_key is the row's values, so importing the same sheet again adds nothing), and the
    // audit of edits and deletions (the old value of every field changed, kept after a delete:
    // no foreign key, on purpose).
    R"sql(
CREATE TABLE experiment_imports (
  experiment_id INTEGER PRIMARY KEY,
  row_key TEXT NOT NULL UNIQUE,
  source_file TEXT NOT NULL,
  source_line INTEGER NOT NULL CHECK (source_line >= 1),
  imported_at TEXT NOT NULL
);
CREATE TABLE experiment_audit (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER NOT NULL,
  action TEXT NOT NULL CHECK (action IN ('edit', 'delete')),
  field TEXT NOT NULL DEFAULT '',
  old_value TEXT,
  new_value TEXT,
  reason TEXT NOT NULL DEFAULT '',
  changed_at TEXT NOT NULL
);
CREATE INDEX experiment_audit_by_experiment ON experiment_audit(experiment_id);
)sql",
    // 9 -> 10: rig records (issue 18): eccentric calibrations with a date and a history (a new one
    // never rewrites an older one; an experiment uses the one valid at its created_at), and the
    // displacement sensors' records (model, serial, gain, offset, unit, date; a newer record for
    // a channel supersedes the older, which stays). The undated rows of eccentric_calibration
    // become one undated calibration per rig and axis (calibrated_on NULL: valid from the
    // start, so old files analyse as before); that table is kept as it was and no longer written.
    R"sql(
CREATE TABLE eccentric_calibrations (
  id INTEGER PRIMARY KEY,
  rig_id INTEGER NOT NULL REFERENCES rigs(id) ON DELETE CASCADE,
  axis TEXT NOT NULL CHECK (axis IN ('x', 'y', 'z')),
  calibrated_on TEXT CHECK (calibrated_on IS NULL OR calibrated_on GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]'),
  note TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL
);
CREATE INDEX eccentric_calibrations_by_rig ON eccentric_calibrations(rig_id, axis, calibrated_on);
CREATE TABLE eccentric_calibration_points (
  calibration_id INTEGER NOT NULL REFERENCES eccentric_calibrations(id) ON DELETE CASCADE,
  setting REAL NOT NULL,
  amplitude_m REAL NOT NULL CHECK (amplitude_m >= 0),
  reference_load_kg REAL NOT NULL CHECK (reference_load_kg >= 0),
  PRIMARY KEY (calibration_id, setting)
);
INSERT INTO eccentric_calibrations (rig_id, axis, calibrated_on, note, created_at)
  SELECT DISTINCT rig_id, axis, NULL, 'migrated from the undated eccentric_calibration table: date unknown',
         strftime('%Y-%m-%dT%H:%M:%fZ', 'now')
  FROM eccentric_calibration ORDER BY rig_id, axis;
INSERT INTO eccentric_calibration_points (calibration_id, setting, amplitude_m, reference_load_kg)
  SELECT c.id, o.setting, o.amplitude_m, o.reference_load_kg
  FROM eccentric_calibration o JOIN eccentric_calibrations c ON c.rig_id = o.rig_id AND c.axis = o.axis;
CREATE TABLE sensor_records (
  id INTEGER PRIMARY KEY,
  rig_id INTEGER NOT NULL REFERENCES rigs(id) ON DELETE CASCADE,
  channel TEXT NOT NULL CHECK (length(channel) > 0),
  model TEXT NOT NULL CHECK (length(model) > 0),
  serial TEXT NOT NULL CHECK (length(serial) > 0),
  gain REAL NOT NULL CHECK (gain <> 0),
  offset_m REAL NOT NULL,
  unit TEXT NOT NULL CHECK (length(unit) > 0),
  calibrated_on TEXT NOT NULL CHECK (calibrated_on GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]'),
  note TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL
);
CREATE INDEX sensor_records_by_channel ON sensor_records(rig_id, channel, id);
-- The record in force per rig and channel: the newest one added.
CREATE VIEW sensor_records_current AS
  SELECT s.* FROM sensor_records s
  WHERE s.id = (SELECT max(t.id) FROM sensor_records t WHERE t.rig_id = s.rig_id AND t.channel = s.channel);
)sql",
    // 10 -> 11: views for pandas (issue 18 "Python"): pd.read_sql("SELECT * FROM experiments_view",
    // con) gives one typed row per experiment with names instead of ids and every column's unit in
    // its name, nothing to decode or pivot by hand. Views only: no data moves, old files migrate.
    // Sensor samples stay BLOBs of little-endian doubles (SQLite 3.40 cannot unpack them in SQL):
    // sensor_runs_view summarises the runs, the Python module (docs/python.md) reads the samples.
    R"sql(
CREATE VIEW experiments_view AS
SELECT e.id AS experiment_id, r.name AS rig, p.name AS powder, c.name AS container,
  e.powder_mass_kg, e.balance_resolution_kg, p.material_key, p.particle_density_kg_m3,
  c.inner_diameter_m AS container_inner_diameter_m, c.height_m AS container_height_m,
  e.inverter_frequency_x_hz, e.inverter_frequency_y_hz, e.inverter_frequency_z_hz,
  e.eccentric_setting_x, e.eccentric_setting_y, e.eccentric_setting_z,
  e.vibration_duration_s, e.carrying_table, e.operator, e.note, e.created_at,
  b.packing_density AS packing_density_before, b.standard_uncertainty AS packing_density_before_u,
  b.bulk_density_kg_m3 AS bulk_density_before_kg_m3, b.mean_height_m AS mean_height_before_m,
  b.height_std_m AS height_std_before_m,
  a.packing_density AS packing_density_after, a.standard_uncertainty AS packing_density_after_u,
  a.bulk_density_kg_m3 AS bulk_density_after_kg_m3, a.mean_height_m AS mean_height_after_m,
  a.height_std_m AS height_std_after_m,
  a.packing_density - b.packing_density AS packing_density_gain
FROM experiments e
JOIN rigs r ON r.id = e.rig_id
JOIN powders p ON p.id = e.powder_id
JOIN containers c ON c.id = e.container_id
LEFT JOIN experiment_densities b ON b.experiment_id = e.id AND b.phase = 'before'
LEFT JOIN experiment_densities a ON a.experiment_id = e.id AND a.phase = 'after';
CREATE VIEW height_readings_view AS
SELECT h.experiment_id, p.name AS powder, c.name AS container, h.phase, h.point_index, h.height_m
FROM height_readings h
JOIN experiments e ON e.id = h.experiment_id
JOIN powders p ON p.id = e.powder_id
JOIN containers c ON c.id = e.container_id;
CREATE VIEW sensor_runs_view AS
SELECT r.id AS run_id, r.experiment_id, r.source_uri, r.channels,
  length(r.channels) - length(replace(r.channels, ',', '')) + 1 AS channel_count,
  r.status, r.tick_resolution_s,
  (SELECT count(*) FROM sensor_samples s WHERE s.run_id = r.id) AS sample_count,
  (SELECT min(s.tick) FROM sensor_samples s WHERE s.run_id = r.id) * r.tick_resolution_s AS first_time_s,
  (SELECT max(s.tick) FROM sensor_samples s WHERE s.run_id = r.id) * r.tick_resolution_s AS last_time_s,
  (SELECT count(*) FROM sensor_quarantine q WHERE q.run_id = r.id) AS quarantined_count,
  (SELECT count(*) FROM sensor_events v WHERE v.run_id = r.id) AS event_count,
  r.started_at, r.ended_at, r.recorder_host, r.metadata_json
FROM sensor_runs r;
CREATE VIEW sensor_events_view AS
SELECT v.run_id, v.tick * r.tick_resolution_s AS time_s, v.kind, v.detail
FROM sensor_events v JOIN sensor_runs r ON r.id = v.run_id;
CREATE VIEW simulations_view AS
SELECT s.id AS simulation_id, s.kind, s.series_name, s.experiment_id, p.name AS powder, c.name AS container,
  s.status, s.particle_count, s.seed, s.threads, s.dt_s, s.wall_s,
  mx.amplitude_m AS amplitude_x_m, mx.frequency_hz AS frequency_x_hz, mx.phase_rad AS phase_x_rad,
  my.amplitude_m AS amplitude_y_m, my.frequency_hz AS frequency_y_hz, my.phase_rad AS phase_y_rad,
  mz.amplitude_m AS amplitude_z_m, mz.frequency_hz AS frequency_z_hz, mz.phase_rad AS phase_z_rad,
  (SELECT value FROM simulation_results k WHERE k.simulation_id = s.id AND k.key = 'packing_density_bulk_eq8')
    AS packing_density_bulk_eq8,
  s.code_version, s.content_hash, s.output_dir, s.created_at
FROM simulations s
LEFT JOIN powders p ON p.id = s.powder_id
LEFT JOIN containers c ON c.id = s.container_id
LEFT JOIN simulation_motion mx ON mx.simulation_id = s.id AND mx.axis = 'x'
LEFT JOIN simulation_motion my ON my.simulation_id = s.id AND my.axis = 'y'
LEFT JOIN simulation_motion mz ON mz.simulation_id = s.id AND mz.axis = 'z';
CREATE VIEW simulation_results_view AS
SELECT k.simulation_id, s.kind, s.experiment_id, k.key, k.value, k.unit
FROM simulation_results k JOIN simulations s ON s.id = k.simulation_id;
CREATE VIEW simulation_series_view AS
SELECT t.simulation_id, s.kind, s.experiment_id, t.name, t.t_s, t.value
FROM simulation_series t JOIN simulations s ON s.id = t.simulation_id;
CREATE VIEW twin_predictions_view AS
SELECT t.id AS prediction_id, t.experiment_id, p.name AS powder, c.name AS container,
  t.quantity, t.extrapolated_to_s, t.value, t.u, t.u_replicas, t.u_extrapolation, t.u_size,
  t.raw_value, t.size_error, t.correction, t.law, t.replicas, t.particles, t.converged, t.code_version, t.created_at
FROM twin_predictions t
LEFT JOIN experiments x ON x.id = t.experiment_id
LEFT JOIN powders p ON p.id = x.powder_id
LEFT JOIN containers c ON c.id = x.container_id;
CREATE VIEW twin_calibration_parameters_view AS
SELECT k.id AS calibration_id, p.name AS powder, k.created_at, k.status, k.active, k.code_version,
  q.name AS parameter, q.unit, q.prior_lo, q.prior_hi, q.mean, q.sd, q.ci68_lo, q.ci68_hi, q.ci95_lo, q.ci95_hi
FROM twin_calibrations k
JOIN powders p ON p.id = k.powder_id
JOIN twin_calibration_parameters q ON q.calibration_id = k.id;
CREATE VIEW twin_calibration_experiments_view AS
SELECT k.id AS calibration_id, p.name AS powder, k.active, x.experiment_id, x.measured, x.measured_u,
  x.calibrated, x.calibrated_u, x.residual_z
FROM twin_calibrations k
JOIN powders p ON p.id = k.powder_id
JOIN twin_calibration_experiments x ON x.calibration_id = k.id;
)sql",
};

}  // namespace

int latest_schema_version() noexcept { return static_cast<int>(cMigrations.size()); }

int schema_version(Connection& db) {
  Statement st = db.prepare("PRAGMA user_version");
  st.step();
  return static_cast<int>(st.column_int64(0));
}

void migrate(Connection& db, int target_version) {
  const int latest = latest_schema_version();
  if (target_version < 0) target_version = latest;
  int version = schema_version(db);
  if (version > latest)
    throw InputError(db.file(), "database schema version " + std::to_string(version) +
                                    " is newer than this rigtwin knows (" + std::to_string(latest) +
                                    "); refusing to open it — use a newer rigtwin");
  if (version >= target_version) return;
  if (db.read_only())
    throw InputError(db.file(), "database schema version " + std::to_string(version) +
                                    " needs migrating to " + std::to_string(target_version) +
                                    ", but the file was opened read-only");
  while (version < target_version) {
    Transaction tx(db);
    // Re-read inside the write lock: another process may have migrated meanwhile.
    version = schema_version(db);
    if (version >= target_version) break;
    db.exec(cMigrations[static_cast<std::size_t>(version)]);
    // PRAGMA takes no bound parameters; the value is our own integer, not user input.
    db.exec("PRAGMA user_version = " + std::to_string(version + 1));
    tx.commit();
    ++version;
  }
}

Connection open_database(const std::string& file, OpenMode mode, int busy_timeout_ms) {
  Connection db(file, mode, busy_timeout_ms);
  migrate(db);
  return db;
}

std::string utc_now_iso8601() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

}  // namespace rigtwin::db
