// rigtwin.Database: opening, closing, the Python class and the experiments (the sensor runs and
// the simulations are in their own files).
#include "database.hpp"

#include <sqlite3.h>

#include <utility>
#include <vector>

#include "convert.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::python {

namespace {

db::Connection open_for_reading(const std::string& path, bool read_only) {
  if (read_only) return db::open_database(path, db::OpenMode::read_only);
  try {
    return db::open_database(path, db::OpenMode::read_write);
  } catch (const db::Error& e) {
    if (e.primary_code() != SQLITE_READONLY) throw;
    return db::open_database(path, db::OpenMode::read_only);
  }
}

const char* const cAxisNames[3] = {"x", "y", "z"};

// One phase's columns, named as experiments_view names them (docs/schema.md); None (and no
// heights) when the phase was not measured.
void put_phase(py::dict& d, const db::Experiment& e, const std::string& phase) {
  const db::PhaseDensity* p = nullptr;
  for (const auto& ph : e.phases)
    if (ph.phase == phase) p = &ph;
  const std::pair<std::string, double> columns[] = {
      {"packing_density_" + phase, p ? p->density.packing_density : 0.0},
      {"packing_density_" + phase + "_u", p ? p->density.standard_uncertainty : 0.0},
      {"bulk_density_" + phase + "_kg_m3", p ? p->density.bulk_density_kg_m3 : 0.0},
      {"mean_height_" + phase + "_m", p ? p->density.mean_height_m : 0.0},
      {"height_std_" + phase + "_m", p ? p->density.height_std_m : 0.0}};
  for (const auto& [key, value] : columns) d[py::str(key)] = p ? py::cast(value) : py::object(py::none());
  d[py::str("heights_" + phase + "_m")] = to_numpy(p ? p->heights_m : std::vector<double>{});
}

py::dict experiment_dict(const db::Experiment& e) {
  py::dict d;
  d["experiment_id"] = e.id;
  d["rig"] = e.rig_name;
  d["powder"] = e.powder_name;
  d["container"] = e.container_name;
  d["rig_id"] = e.rig_id;
  d["powder_id"] = e.powder_id;
  d["container_id"] = e.container_id;
  d["powder_mass_kg"] = e.powder_mass_kg;
  d["balance_resolution_kg"] = e.balance_resolution_kg;
  d["particle_density_kg_m3"] = e.particle_density_kg_m3;
  d["container_inner_diameter_m"] = e.container_diameter_m;
  for (std::size_t a = 0; a < 3; ++a) {
    d[py::str(std::string("inverter_frequency_") + cAxisNames[a] + "_hz")] = e.inverter_frequency_hz[a];
    d[py::str(std::string("eccentric_setting_") + cAxisNames[a])] = e.eccentric_setting[a];
  }
  d["vibration_duration_s"] = e.vibration_duration_s;
  d["carrying_table"] = std::string(model::to_string(e.table));
  d["operator"] = e.operator_name;
  d["note"] = e.note;
  d["created_at"] = e.created_at;
  put_phase(d, e, "before");
  put_phase(d, e, "after");
  return d;
}

}  // namespace

Database::Database(const std::string& path, bool read_only) : mPath(path), mConn(open_for_reading(path, read_only)) {}

db::Connection& Database::conn() {
  if (!mConn) throw InputError("database", mPath + " is closed");
  return *mConn;
}

int Database::schema_version() { return db::schema_version(conn()); }

py::list Database::experiments() {
  py::list out;
  for (const db::Experiment& e : db::list_experiments(conn())) out.append(experiment_dict(e));
  return out;
}

py::dict Database::experiment(std::int64_t id) { return experiment_dict(db::get_experiment(conn(), id)); }

void bind_database(py::module_& m) {
  py::class_<Database>(m, "Database", R"doc(
A rigtwin SQLite file opened for reading (rigtwin.open_database). Every method returns copies:
dicts, lists and numpy arrays that stay valid after the database is closed. Keys carry their
units (_m, _s, _hz, _kg); docs/python.md lists them.)doc")
      .def_property_readonly("path", &Database::path, "the file's path as given")
      .def_property_readonly("closed", &Database::closed, "True after close()")
      .def_property_readonly("schema_version", &Database::schema_version, "PRAGMA user_version of the file")
      .def("close", &Database::close, "close the file; later calls raise rigtwin.InputError")
      .def("__enter__", [](Database& d) -> Database& { return d; }, py::return_value_policy::reference)
      .def("__exit__", [](Database& d, const py::args&) { d.close(); })
      .def("experiments", &Database::experiments,
           "every experiment as a dict (the columns of experiments_view, plus heights_before_m and "
           "heights_after_m as numpy arrays), by id ascending; pandas.DataFrame(db.experiments()) makes a table")
      .def("experiment", &Database::experiment, py::arg("experiment_id"),
           "one experiment as experiments() gives it; rigtwin.InputError (a ValueError) for an unknown id")
      .def("sensor_runs", &Database::sensor_runs,
           "every sensor run as a dict (no samples: run_id, experiment_id, source_uri, channels, status, "
           "sample_count, ...), by id ascending")
      .def("sensor_run", &Database::sensor_run, py::arg("run_id"),
           "one run with its samples: time_s and ticks (numpy arrays, ascending tick order), one array per "
           "channel in metres named '<channel>_m' (NaN = dropout), channels, metadata (dict), status, events")
      .def("simulations", &Database::simulations,
           "every stored simulation as a dict (kind, experiment_id, motion per axis, results, ...), no series")
      .def("simulation", &Database::simulation, py::arg("simulation_id"),
           "one simulation as simulations() gives it, plus its scene_text and output_dir")
      .def("simulation_series", &Database::simulation_series, py::arg("simulation_id"),
           "a simulation's time series: t_s (the union of their sample times) and one numpy array per "
           "series name (names carry units, e.g. kinetic_energy_j; NaN where a series has no sample)")
      .def("__repr__", [](const Database& d) {
        return "<rigtwin.Database '" + d.path() + "'" + (d.closed() ? " closed>" : ">");
      });

  m.def("open_database", [](const std::string& path, bool read_only) { return Database(path, read_only); },
        py::arg("path"), py::arg("read_only") = false, R"doc(
Opens a rigtwin SQLite file for reading. read_only=False (default): opened as every rigtwin
command opens it, so an older schema is migrated first (the file must be writable for that; a
file that is not is opened read-only); read_only=True: never written, and a file that needs
migrating raises rigtwin.InputError. A missing file raises rigtwin.DatabaseError.)doc");
}

}  // namespace rigtwin::python
