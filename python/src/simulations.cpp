// rigtwin.Database.simulations(), .simulation(id) and .simulation_series(id).
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "convert.hpp"
#include "database.hpp"
#include "rigtwin/db/simulations.hpp"

namespace rigtwin::python {

namespace {

py::dict simulation_dict(const db::SimulationRecord& r) {
  py::dict d;
  d["simulation_id"] = r.id;
  d["kind"] = std::string(db::to_string(r.kind));
  d["series_name"] = r.series_name;
  d["experiment_id"] = optional_value(r.experiment_id);
  d["powder_id"] = optional_value(r.powder_id);
  d["container_id"] = optional_value(r.container_id);
  d["status"] = r.status;
  d["seed"] = r.seed;
  d["threads"] = r.threads;
  d["dt_s"] = r.dt_s;
  d["wall_s"] = r.wall_s;
  d["particle_count"] = r.particle_count;
  d["code_version"] = r.code_version;
  d["content_hash"] = r.content_hash;
  d["created_at"] = r.created_at;
  // The motion per axis as simulations_view names it; None for an axis that did not move.
  for (const char axis : {'x', 'y', 'z'}) {
    const db::SimulationAxisMotion* m = nullptr;
    for (const auto& am : r.motion)
      if (am.axis == axis) m = &am;
    const std::string a(1, axis);
    d[py::str("amplitude_" + a + "_m")] = m ? py::cast(m->amplitude_m) : py::object(py::none());
    d[py::str("frequency_" + a + "_hz")] = m ? py::cast(m->frequency_hz) : py::object(py::none());
    d[py::str("phase_" + a + "_rad")] = m ? py::cast(m->phase_rad) : py::object(py::none());
  }
  py::dict results, units;
  for (const auto& res : r.results) {
    results[py::str(res.key)] = finite_or_none(res.value);
    units[py::str(res.key)] = res.unit;
  }
  d["results"] = results;
  d["result_units"] = units;
  d["physics"] = json_to_python(r.physics_json);
  return d;
}

}  // namespace

py::list Database::simulations() {
  py::list out;
  for (const db::SimulationRecord& r : db::list_simulations(conn())) out.append(simulation_dict(r));
  return out;
}

py::dict Database::simulation(std::int64_t id) {
  const db::SimulationRecord r = db::get_simulation(conn(), id, false);
  py::dict d = simulation_dict(r);
  d["scene_text"] = r.scene_text;
  d["output_dir"] = r.output_dir;
  return d;
}

py::dict Database::simulation_series(std::int64_t id) {
  const db::SimulationRecord r = db::get_simulation(conn(), id, true);
  // The union of the sample times, as `rigtwin export series` writes them: each series fills the
  // rows it has (the check series share the run's checks; the strobe series have their own).
  std::map<double, std::size_t> row_of;
  for (const auto& s : r.series)
    for (const double t : s.t_s) row_of.emplace(t, 0);
  std::vector<double> t_s;
  t_s.reserve(row_of.size());
  for (auto& [t, row] : row_of) {
    row = t_s.size();
    t_s.push_back(t);
  }
  py::dict d;
  d["t_s"] = to_numpy(t_s);
  for (const auto& s : r.series) {
    std::vector<double> column(t_s.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < s.t_s.size(); ++i) column[row_of.at(s.t_s[i])] = s.values[i];
    d[py::str(s.name)] = to_numpy(column);
  }
  return d;
}

}  // namespace rigtwin::python
