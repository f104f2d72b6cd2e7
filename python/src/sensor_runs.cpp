// rigtwin.Database.sensor_runs() and .sensor_run(id): the runs' samples as numpy arrays. Time is
// db::SensorRunData::times_s() (tick x tick resolution, the one conversion every rigtwin reader
// uses), so an array here lines up with `rigtwin daq analyze --run` and the twin.
#include <string>

#include "rigtwin/model/channel_name.hpp"
#include "convert.hpp"
#include "database.hpp"
#include "rigtwin/db/sensor_runs.hpp"

namespace rigtwin::python {

namespace {

py::list string_list(const std::vector<std::string>& items) {
  py::list out;
  for (const auto& s : items) out.append(s);
  return out;
}

}  // namespace

py::list Database::sensor_runs() {
  py::list out;
  for (const db::SensorRunSummary& r : db::list_sensor_runs(conn())) {
    py::dict d;
    d["run_id"] = r.run_id;
    d["experiment_id"] = optional_value(r.experiment_id);
    d["source_uri"] = r.source_uri;
    d["channels"] = string_list(r.channels);
    d["status"] = std::string(db::to_string(r.status));
    d["tick_resolution_s"] = r.tick_resolution_s;
    d["sample_count"] = r.tick_count;
    d["quarantined_count"] = r.quarantined;
    d["event_count"] = r.events;
    d["started_at"] = r.started_at;
    d["ended_at"] = r.ended_at.empty() ? py::object(py::none()) : py::cast(r.ended_at);
    out.append(d);
  }
  return out;
}

py::dict Database::sensor_run(std::int64_t id) {
  db::Connection& c = conn();
  const db::SensorRunData run = db::load_sensor_run(c, id);
  py::dict d;
  d["run_id"] = run.run_id;
  d["experiment_id"] = optional_value(run.info.experiment_id);
  d["source_uri"] = run.info.source_uri;
  d["channels"] = string_list(run.info.channels);
  d["status"] = std::string(db::to_string(run.status));
  d["tick_resolution_s"] = run.info.tick_resolution_s;
  d["metadata"] = json_to_python(run.info.metadata_json);
  d["quarantined_count"] = run.quarantined;
  d["ticks"] = to_numpy(run.ticks);
  d["time_s"] = to_numpy(run.times_s());
  // One array per channel named with its stored unit (model/channel_name.hpp): "top.x_m",
  // "top.x.accel_m_s2", "top.temperature_c", "top.humidity_fraction".
  for (std::size_t k = 0; k < run.info.channels.size(); ++k) {
    const auto kind = model::parse_channel_kind(run.info.channels[k]);
    const std::string suffix(model::stored_unit_suffix(kind ? kind->quantity : model::Quantity::displacement));
    d[py::str(run.info.channels[k] + "_" + suffix)] = to_numpy(run.channel_values_m(k));
  }
  py::list events;
  for (const db::SensorRunEvent& e : db::load_sensor_run_events(c, id)) {
    py::dict ev;
    ev["tick"] = e.tick;
    ev["time_s"] = static_cast<double>(e.tick) * run.info.tick_resolution_s;
    ev["kind"] = e.kind;
    ev["detail"] = e.detail;
    events.append(ev);
  }
  d["events"] = events;
  return d;
}

}  // namespace rigtwin::python
