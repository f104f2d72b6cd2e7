// Packing experiments: insert with the Eq. 8 densities in one transaction, read back, export CSV.
#include "rigtwin/db/experiments.hpp"

#include <ostream>

#include "rigtwin/db/schema.hpp"
#include "csv_cell.hpp"
#include "experiment_write.hpp"
#include "validate.hpp"

namespace rigtwin::db {

using detail::fmt_num;
using detail::known_names;

namespace {

constexpr std::array<const char*, 3> cAxes = {"x", "y", "z"};

/// Eq. 8 for one phase; the model's field names ("heights[3]") are re-rooted on ours.
model::DensityResult phase_density(const ExperimentInput& in, const Powder& powder, const Container& container,
                                   const Rig& rig, const std::vector<double>& heights, const std::string& field) {
  for (std::size_t i = 0; i < heights.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    detail::require_positive(heights[i], f);
    if (heights[i] > container.height_m)
      throw InputError(f, "bed height " + fmt_num(heights[i]) + " m exceeds the container's height " +
                              fmt_num(container.height_m) + " m");
  }
  if (heights.size() < static_cast<std::size_t>(rig.protocol_height_count))
    throw InputError(field, "rig '" + rig.name + "' asks for " + std::to_string(rig.protocol_height_count) +
                                " heights, got " + std::to_string(heights.size()));
  model::DensityInput d;
  d.powder_mass_kg = in.powder_mass_kg;
  d.particle_density_kg_m3 = powder.particle_density_kg_m3;
  d.particle_density_uncertainty_kg_m3 = powder.particle_density_uncertainty_kg_m3;
  d.container_diameter_m = container.inner_diameter_m;
  d.diameter_tolerance_m = container.diameter_tolerance_m;
  d.balance_resolution_kg = in.balance_resolution_kg;
  d.heights_m = heights;
  d.required_heights = static_cast<std::size_t>(rig.protocol_height_count);
  try {
    return model::packing_density(d);
  } catch (const InputError& e) {
    std::string where = e.where();
    if (where.starts_with("heights")) where = field + where.substr(7);
    std::string what = e.what();
    const std::string prefix = e.where() + ": ";
    if (what.starts_with(prefix)) what = what.substr(prefix.size());
    throw InputError(where, what);
  }
}

using detail::csv_text;

std::vector<std::int64_t> all_ids(Connection& db) {
  std::vector<std::int64_t> ids;
  Statement st = db.prepare("SELECT id FROM experiments ORDER BY id");
  while (st.step()) ids.push_back(st.column_int64(0));
  return ids;
}

}  // namespace

CarryingTable carrying_table_from_string(std::string_view text) {
  if (const std::optional<model::Table> t = model::parse_table(text)) return *t;
  throw InputError("--table", "expected top|middle|bottom, got '" + std::string(text) + "'");
}

namespace detail {

PreparedExperiment prepare_experiment(Connection& db, const ExperimentInput& in) {
  detail::require_positive(in.powder_mass_kg, "powder_mass_kg");
  detail::require_non_negative(in.balance_resolution_kg, "balance_resolution_kg");
  detail::require_non_negative(in.vibration_duration_s, "vibration_duration_s");
  for (std::size_t a = 0; a < 3; ++a) {
    detail::require_non_negative(in.inverter_frequency_hz[a], std::string("inverter_frequency_") + cAxes[a] + "_hz");
    detail::require_finite(in.eccentric_setting[a], std::string("eccentric_setting_") + cAxes[a]);
  }
  if (in.heights_before_m.empty()) throw InputError("heights_before_m", "bed heights before vibration are required");
  if (!in.performed_at.empty()) (void)normalize_utc_time(in.performed_at, "performed_at");

  if (in.rig == "yang2020") ensure_default_rig(db);
  const auto rig = find_rig(db, in.rig);
  if (!rig) throw InputError("rig", "no rig '" + in.rig + "' (known: " + known_names(db, "rigs") + ")");
  const auto powder = find_powder(db, in.powder);
  if (!powder) throw InputError("powder", "no powder '" + in.powder + "' (known: " + known_names(db, "powders") + ")");
  const auto container = find_container(db, in.container);
  if (!container)
    throw InputError("container", "no container '" + in.container + "' (known: " + known_names(db, "containers") + ")");

  PreparedExperiment p{*rig, *powder, *container, {}};
  p.phases.push_back({"before", in.heights_before_m,
                      phase_density(in, *powder, *container, *rig, in.heights_before_m, "heights_before_m")});
  if (!in.heights_after_m.empty())
    p.phases.push_back({"after", in.heights_after_m,
                        phase_density(in, *powder, *container, *rig, in.heights_after_m, "heights_after_m")});
  return p;
}

void bind_experiment_values(Statement& st, int first, const ExperimentInput& in) {
  st.bind(first, in.powder_mass_kg).bind(first + 1, in.balance_resolution_kg);
  for (int a = 0; a < 3; ++a) {
    st.bind(first + 2 + a, in.inverter_frequency_hz[static_cast<std::size_t>(a)]);
    st.bind(first + 5 + a, in.eccentric_setting[static_cast<std::size_t>(a)]);
  }
  st.bind(first + 8, in.vibration_duration_s).bind(first + 9, model::to_string(in.table))
      .bind(first + 10, in.operator_name).bind(first + 11, in.note);
}

void write_phases(Connection& db, std::int64_t id, const std::vector<PhaseDensity>& phases) {
  Statement clear_h = db.prepare("DELETE FROM height_readings WHERE experiment_id = ?");
  clear_h.bind(1, id);
  clear_h.run();
  Statement clear_d = db.prepare("DELETE FROM experiment_densities WHERE experiment_id = ?");
  clear_d.bind(1, id);
  clear_d.run();
  Statement h = db.prepare(
      "INSERT INTO height_readings (experiment_id, phase, point_index, height_m) VALUES (?, ?, ?, ?)");
  Statement d = db.prepare(
      "INSERT INTO experiment_densities (experiment_id, phase, packing_density, standard_uncertainty, "
      "bulk_density_kg_m3, mean_height_m, height_std_m, container_volume_m3, rel_u_height, rel_u_mass, "
      "rel_u_diameter, rel_u_particle_density) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& p : phases) {
    for (std::size_t i = 0; i < p.heights_m.size(); ++i) {
      h.bind(1, id).bind(2, p.phase).bind(3, static_cast<std::int64_t>(i)).bind(4, p.heights_m[i]);
      h.run();
    }
    const auto& r = p.density;
    d.bind(1, id).bind(2, p.phase).bind(3, r.packing_density).bind(4, r.standard_uncertainty)
        .bind(5, r.bulk_density_kg_m3).bind(6, r.mean_height_m).bind(7, r.height_std_m)
        .bind(8, r.container_volume_m3).bind(9, r.rel_u_height).bind(10, r.rel_u_mass)
        .bind(11, r.rel_u_diameter).bind(12, r.rel_u_particle_density);
    d.run();
  }
}

}  // namespace detail

ExperimentInput input_of(const Experiment& e) {
  ExperimentInput in;
  in.rig = e.rig_name;
  in.powder = e.powder_name;
  in.container = e.container_name;
  in.powder_mass_kg = e.powder_mass_kg;
  in.balance_resolution_kg = e.balance_resolution_kg;
  in.inverter_frequency_hz = e.inverter_frequency_hz;
  in.eccentric_setting = e.eccentric_setting;
  in.vibration_duration_s = e.vibration_duration_s;
  in.table = e.table;
  in.operator_name = e.operator_name;
  in.note = e.note;
  in.performed_at = e.created_at;
  for (const auto& p : e.phases) (p.phase == "after" ? in.heights_after_m : in.heights_before_m) = p.heights_m;
  return in;
}

std::int64_t add_experiment(Connection& db, const ExperimentInput& in) {
  // Everything is validated and Eq. 8 computed before the first write; the writes then go in one
  // IMMEDIATE transaction, so an error or a kill leaves the file as it was.
  Transaction tx(db);
  const detail::PreparedExperiment p = detail::prepare_experiment(db, in);
  Statement st = db.prepare(
      "INSERT INTO experiments (rig_id, powder_id, container_id, powder_mass_kg, balance_resolution_kg, "
      "inverter_frequency_x_hz, inverter_frequency_y_hz, inverter_frequency_z_hz, eccentric_setting_x, "
      "eccentric_setting_y, eccentric_setting_z, vibration_duration_s, carrying_table, operator, note, created_at) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, p.rig.id).bind(2, p.powder.id).bind(3, p.container.id);
  detail::bind_experiment_values(st, 4, in);
  st.bind(16, in.performed_at.empty() ? utc_now_iso8601() : normalize_utc_time(in.performed_at, "performed_at"));
  st.run();
  const std::int64_t id = db.last_insert_rowid();
  detail::write_phases(db, id, p.phases);
  tx.commit();
  return id;
}

Experiment get_experiment(Connection& db, std::int64_t id) {
  Statement st = db.prepare(
      "SELECT e.id, r.name, p.name, c.name, e.rig_id, e.powder_id, e.container_id, e.powder_mass_kg, "
      "e.balance_resolution_kg, p.particle_density_kg_m3, c.inner_diameter_m, "
      "e.inverter_frequency_x_hz, e.inverter_frequency_y_hz, e.inverter_frequency_z_hz, "
      "e.eccentric_setting_x, e.eccentric_setting_y, e.eccentric_setting_z, e.vibration_duration_s, "
      "e.carrying_table, e.operator, e.note, e.created_at "
      "FROM experiments e JOIN rigs r ON r.id = e.rig_id JOIN powders p ON p.id = e.powder_id "
      "JOIN containers c ON c.id = e.container_id WHERE e.id = ?");
  st.bind(1, id);
  if (!st.step()) throw InputError("experiment", "experiment " + std::to_string(id) + " not found");
  Experiment e;
  e.id = st.column_int64(0);
  e.rig_name = st.column_text(1);
  e.powder_name = st.column_text(2);
  e.container_name = st.column_text(3);
  e.rig_id = st.column_int64(4);
  e.powder_id = st.column_int64(5);
  e.container_id = st.column_int64(6);
  e.powder_mass_kg = st.column_double(7);
  e.balance_resolution_kg = st.column_double(8);
  e.particle_density_kg_m3 = st.column_double(9);
  e.container_diameter_m = st.column_double(10);
  for (int a = 0; a < 3; ++a) {
    e.inverter_frequency_hz[static_cast<std::size_t>(a)] = st.column_double(11 + a);
    e.eccentric_setting[static_cast<std::size_t>(a)] = st.column_double(14 + a);
  }
  e.vibration_duration_s = st.column_double(17);
  e.table = carrying_table_from_string(st.column_text(18));
  e.operator_name = st.column_text(19);
  e.note = st.column_text(20);
  e.created_at = st.column_text(21);

  Statement d = db.prepare(
      "SELECT phase, packing_density, standard_uncertainty, bulk_density_kg_m3, mean_height_m, height_std_m, "
      "container_volume_m3, rel_u_height, rel_u_mass, rel_u_diameter, rel_u_particle_density "
      "FROM experiment_densities WHERE experiment_id = ? ORDER BY phase = 'after', phase");
  d.bind(1, id);
  Statement h = db.prepare(
      "SELECT height_m FROM height_readings WHERE experiment_id = ? AND phase = ? ORDER BY point_index");
  while (d.step()) {
    PhaseDensity p;
    p.phase = d.column_text(0);
    auto& r = p.density;
    r.packing_density = d.column_double(1);
    r.standard_uncertainty = d.column_double(2);
    r.bulk_density_kg_m3 = d.column_double(3);
    r.mean_height_m = d.column_double(4);
    r.height_std_m = d.column_double(5);
    r.container_volume_m3 = d.column_double(6);
    r.rel_u_height = d.column_double(7);
    r.rel_u_mass = d.column_double(8);
    r.rel_u_diameter = d.column_double(9);
    r.rel_u_particle_density = d.column_double(10);
    h.bind(1, id).bind(2, p.phase);
    while (h.step()) p.heights_m.push_back(h.column_double(0));
    h.reset();
    e.phases.push_back(std::move(p));
  }
  return e;
}

std::vector<Experiment> list_experiments(Connection& db) {
  std::vector<Experiment> out;
  for (auto id : all_ids(db)) out.push_back(get_experiment(db, id));
  return out;
}

void export_experiments_csv(Connection& db, std::ostream& out, const std::vector<std::int64_t>& ids) {
  out << "experiment_id,created_at,rig,powder,container,powder_mass_kg,balance_resolution_kg,"
         "particle_density_kg_m3,container_diameter_m,inverter_frequency_x_hz,inverter_frequency_y_hz,"
         "inverter_frequency_z_hz,eccentric_setting_x,eccentric_setting_y,eccentric_setting_z,"
         "vibration_duration_s,carrying_table,operator,phase,height_count,heights_m,mean_height_m,"
         "height_std_m,packing_density,standard_uncertainty,bulk_density_kg_m3,note\n";
  for (auto id : ids.empty() ? all_ids(db) : ids) {
    const Experiment e = get_experiment(db, id);
    for (const auto& p : e.phases) {
      std::string heights;
      for (double v : p.heights_m) heights += (heights.empty() ? "" : ";") + fmt_num(v);
      out << e.id << ',' << e.created_at << ',' << csv_text(e.rig_name) << ',' << csv_text(e.powder_name) << ','
          << csv_text(e.container_name) << ',' << fmt_num(e.powder_mass_kg) << ','
          << fmt_num(e.balance_resolution_kg) << ',' << fmt_num(e.particle_density_kg_m3) << ','
          << fmt_num(e.container_diameter_m);
      for (double f : e.inverter_frequency_hz) out << ',' << fmt_num(f);
      for (double s : e.eccentric_setting) out << ',' << fmt_num(s);
      out << ',' << fmt_num(e.vibration_duration_s) << ',' << model::to_string(e.table) << ',' << csv_text(e.operator_name)
          << ',' << p.phase << ',' << p.heights_m.size() << ',' << heights << ',' << fmt_num(p.density.mean_height_m)
          << ',' << fmt_num(p.density.height_std_m) << ',' << fmt_num(p.density.packing_density) << ','
          << fmt_num(p.density.standard_uncertainty) << ',' << fmt_num(p.density.bulk_density_kg_m3) << ','
          << csv_text(e.note) << '\n';
    }
  }
}

}  // namespace rigtwin::db
