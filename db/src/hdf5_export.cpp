// See hdf5_export.hpp; the layout is documented in docs/hdf5.md. The serial HDF5 C API (Debian's
// libhdf5-dev), every handle closed by an RAII owner so an error half-way leaks nothing.
#include "rigtwin/db/hdf5_export.hpp"

#include "rigtwin/model/channel_name.hpp"

#include <hdf5.h>

#include <array>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::db {
namespace {

/// One HDF5 identifier, closed by its own closer (H5Fclose, H5Gclose, ...).
class H5Handle {
 public:
  H5Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : mId(id), mClose(close) {
    if (id < 0) throw InputError("hdf5", "HDF5 could not " + what);
  }
  H5Handle(H5Handle&& o) noexcept : mId(std::exchange(o.mId, -1)), mClose(o.mClose) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  H5Handle& operator=(H5Handle&&) = delete;
  ~H5Handle() {
    if (mId >= 0) mClose(mId);
  }
  [[nodiscard]] hid_t get() const noexcept { return mId; }

 private:
  hid_t mId;
  herr_t (*mClose)(hid_t);
};

void check(herr_t status, const std::string& what) {
  if (status < 0) throw InputError("hdf5", "HDF5 could not " + what);
}

H5Handle group(hid_t parent, const std::string& name) {
  return {H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create group " + name};
}

H5Handle utf8_string_type() {
  H5Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "make a string type");
  check(H5Tset_size(t.get(), H5T_VARIABLE), "size a string type");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "set UTF-8");
  return t;
}

void attr_string(hid_t obj, const char* name, const std::string& value) {
  const H5Handle type = utf8_string_type();
  const H5Handle space(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar space");
  const H5Handle a(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   std::string("create attribute ") + name);
  const char* text = value.c_str();
  check(H5Awrite(a.get(), type.get(), &text), std::string("write attribute ") + name);
}

template <class T>
void attr_numbers(hid_t obj, const char* name, const T* values, hsize_t n) {
  const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  const H5Handle space(n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose, "make a space");
  const H5Handle a(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   std::string("create attribute ") + name);
  check(H5Awrite(a.get(), type, values), std::string("write attribute ") + name);
}
void attr_double(hid_t obj, const char* name, double v) { attr_numbers(obj, name, &v, 1); }
void attr_int(hid_t obj, const char* name, std::int64_t v) { attr_numbers(obj, name, &v, 1); }

/// A 1-D dataset (a scalar one when `scalar`) with its `unit` attribute.
template <class T>
void dataset(hid_t parent, const std::string& name, const T* values, hsize_t n, const std::string& unit,
             bool scalar = false) {
  const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  const H5Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose, "make a space");
  const H5Handle d(H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose, "create dataset " + name);
  if (n > 0) check(H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), "write dataset " + name);
  attr_string(d.get(), "unit", unit);
}
void dataset(hid_t parent, const std::string& name, const std::vector<double>& v, const std::string& unit) {
  dataset(parent, name, v.data(), v.size(), unit);
}
void scalar(hid_t parent, const std::string& name, double v, const std::string& unit) {
  dataset(parent, name, &v, 1, unit, true);
}

void text_dataset(hid_t parent, const std::string& name, const std::string& text) {
  const H5Handle type = utf8_string_type();
  const H5Handle space(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar space");
  const H5Handle d(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose, "create dataset " + name);
  const char* p = text.c_str();
  check(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), "write dataset " + name);
}

/// The unit a series or result name ends in (the project's rule: units in names); "1" if none.
std::string unit_of_name(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 9> cSuffixes = {{
      {"_kg_m3", "kg/m^3"}, {"_m_s", "m/s"}, {"_m3", "m^3"}, {"_kg", "kg"}, {"_hz", "Hz"},
      {"_rad", "rad"}, {"_j", "J"}, {"_s", "s"}, {"_m", "m"}}};
  for (const auto& [suffix, unit] : cSuffixes) {
    if (name.size() > suffix.size() && name.substr(name.size() - suffix.size()) == suffix) return std::string(unit);
  }
  return "1";
}

void write_experiment(hid_t parent, const Experiment& e) {
  const H5Handle g = group(parent, std::to_string(e.id));
  attr_string(g.get(), "powder", e.powder_name);
  attr_string(g.get(), "container", e.container_name);
  attr_string(g.get(), "rig", e.rig_name);
  attr_string(g.get(), "table", std::string(model::to_string(e.table)));
  attr_double(g.get(), "mass_kg", e.powder_mass_kg);
  attr_double(g.get(), "balance_resolution_kg", e.balance_resolution_kg);
  attr_double(g.get(), "particle_density_kg_m3", e.particle_density_kg_m3);
  attr_double(g.get(), "container_diameter_m", e.container_diameter_m);
  attr_numbers(g.get(), "inverter_frequency_hz", e.inverter_frequency_hz.data(), 3);
  attr_numbers(g.get(), "eccentric_setting", e.eccentric_setting.data(), 3);
  attr_double(g.get(), "duration_s", e.vibration_duration_s);
  attr_string(g.get(), "operator", e.operator_name);
  attr_string(g.get(), "note", e.note);
  attr_string(g.get(), "created_at", e.created_at);
  for (const auto& p : e.phases) {  // "before", then "after" when measured
    dataset(g.get(), "heights_" + p.phase + "_m", p.heights_m, "m");
    scalar(g.get(), "packing_density_" + p.phase, p.density.packing_density, "1");
    scalar(g.get(), "packing_density_u_" + p.phase, p.density.standard_uncertainty, "1");
    scalar(g.get(), "bulk_density_" + p.phase + "_kg_m3", p.density.bulk_density_kg_m3, "kg/m^3");
    scalar(g.get(), "mean_height_" + p.phase + "_m", p.density.mean_height_m, "m");
  }
}

void write_sensor_run(hid_t parent, const SensorRunData& r) {
  const H5Handle g = group(parent, std::to_string(r.run_id));
  attr_string(g.get(), "source_uri", r.info.source_uri);
  attr_string(g.get(), "status", std::string(to_string(r.status)));
  attr_string(g.get(), "metadata", r.info.metadata_json);
  attr_double(g.get(), "tick_resolution_s", r.info.tick_resolution_s);
  if (r.info.experiment_id) attr_int(g.get(), "experiment_id", *r.info.experiment_id);
  attr_int(g.get(), "quarantined_lines", static_cast<std::int64_t>(r.quarantined));
  dataset(g.get(), "ticks", r.ticks.data(), r.ticks.size(), "tick");
  dataset(g.get(), "time_s", r.times_s(), "s");
  for (std::size_t c = 0; c < r.info.channels.size(); ++c) {
    // Each kind in its stored SI unit (model/channel_name.hpp): m, m/s^2, degC, 1. NaN: a missing reading.
    const auto kind = model::parse_channel_kind(r.info.channels[c]);
    dataset(g.get(), r.info.channels[c], r.channel_values_m(c),
            std::string(model::stored_unit(kind ? kind->quantity : model::Quantity::displacement)));
  }
}

void write_simulation(hid_t parent, const SimulationRecord& s) {
  const H5Handle g = group(parent, std::to_string(s.id));
  attr_string(g.get(), "kind", std::string(to_string(s.kind)));
  attr_string(g.get(), "status", s.status);
  attr_string(g.get(), "code_version", s.code_version);
  attr_string(g.get(), "created_at", s.created_at);
  attr_string(g.get(), "physics", s.physics_json);
  attr_string(g.get(), "series_name", s.series_name);
  attr_int(g.get(), "seed", s.seed);
  attr_int(g.get(), "threads", s.threads);
  attr_int(g.get(), "particle_count", s.particle_count);
  attr_double(g.get(), "dt_s", s.dt_s);
  attr_double(g.get(), "wall_s", s.wall_s);
  if (s.experiment_id) attr_int(g.get(), "experiment_id", *s.experiment_id);
  text_dataset(g.get(), "scene_toml", s.scene_text);  // a dataset: scenes may pass the 64 KiB attribute limit
  {
    const H5Handle m = group(g.get(), "motion");
    for (const auto& a : s.motion) {
      const H5Handle ax = group(m.get(), std::string(1, a.axis));
      scalar(ax.get(), "amplitude_m", a.amplitude_m, "m");
      scalar(ax.get(), "frequency_hz", a.frequency_hz, "Hz");
      scalar(ax.get(), "phase_rad", a.phase_rad, "rad");
    }
  }
  {
    const H5Handle res = group(g.get(), "results");
    for (const auto& r : s.results) scalar(res.get(), r.key, r.value, r.unit.empty() ? "1" : r.unit);
  }
  const H5Handle ser = group(g.get(), "series");
  for (const auto& x : s.series) {
    const H5Handle one = group(ser.get(), x.name);
    dataset(one.get(), "t_s", x.t_s, "s");
    dataset(one.get(), "values", x.values, unit_of_name(x.name));
  }
}

/// BEGIN ... COMMIT around the reads: one snapshot of the file.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(Connection& db) : mDb(db) { mDb.exec("BEGIN"); }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;
  ~ReadSnapshot() {
    try {
      mDb.exec("COMMIT");
    } catch (...) {  // a read-only snapshot has nothing to lose
    }
  }

 private:
  Connection& mDb;
};

}  // namespace

Hdf5ExportSummary export_hdf5(Connection& db, const std::filesystem::path& file, const Hdf5Selection& sel) {
  const ReadSnapshot snapshot(db);
  // Everything read (and every id checked) before the file is created.
  std::vector<Experiment> experiments;
  if (sel.experiments) {
    for (const auto id : *sel.experiments) experiments.push_back(get_experiment(db, id));
  } else {
    experiments = list_experiments(db);
  }
  std::vector<std::int64_t> run_ids;
  if (sel.sensor_runs) {
    run_ids = *sel.sensor_runs;
    for (const auto id : run_ids) (void)sensor_run_progress(db, id);  // throws for an unknown id
  } else {
    for (const auto& r : list_sensor_runs(db)) run_ids.push_back(r.run_id);
  }
  std::vector<std::int64_t> sim_ids;
  if (sel.simulations) {
    sim_ids = *sel.simulations;
    for (const auto id : sim_ids) (void)get_simulation(db, id, false);
  } else {
    for (const auto& s : list_simulations(db)) sim_ids.push_back(s.id);
  }

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions here, not text on stderr
  const H5Handle f(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                   "create " + file.string());
  attr_int(f.get(), "rigtwin_hdf5_version", kHdf5FormatVersion);
  attr_string(f.get(), "units", "SI; every dataset has a 'unit' attribute (\"1\": dimensionless)");
  Hdf5ExportSummary summary;
  {
    const H5Handle g = group(f.get(), "experiments");
    for (const auto& e : experiments) write_experiment(g.get(), e);
    summary.experiments = experiments.size();
  }
  {
    const H5Handle g = group(f.get(), "sensor_runs");
    for (const auto id : run_ids) write_sensor_run(g.get(), load_sensor_run(db, id));  // one run in memory at a time
    summary.sensor_runs = run_ids.size();
  }
  {
    const H5Handle g = group(f.get(), "simulations");
    for (const auto id : sim_ids) write_simulation(g.get(), get_simulation(db, id, true));
    summary.simulations = sim_ids.size();
  }
  check(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), "flush " + file.string());
  return summary;
}

}  // namespace rigtwin::db
