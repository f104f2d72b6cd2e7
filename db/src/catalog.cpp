// Rigs, powders and containers: the things experiments refer to (see experiments.hpp).
#include <algorithm>
#include <cmath>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/rig_records.hpp"
#include "eccentric_store.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/material.hpp"
#include "rigtwin/model/psd.hpp"
#include "validate.hpp"

namespace rigtwin::db {

using detail::as_id;
using detail::fmt_num;

namespace {

constexpr const char* cDefaultRig = "yang2020";

std::string axis_text(char axis, const std::string& field) {
  if (axis != 'x' && axis != 'y' && axis != 'z')
    throw InputError(field, std::string("expected axis x, y or z, got '") + axis + "'");
  return std::string(1, axis);
}

/// Looks a row up by decimal id first, then by name; returns its id.
std::optional<std::int64_t> resolve(Connection& db, const char* table, const std::string& name_or_id) {
  // `table` is one of our own constants, never user text.
  if (const auto id = as_id(name_or_id)) {
    Statement st = db.prepare(std::string("SELECT id FROM ") + table + " WHERE id = ?");
    st.bind(1, *id);
    if (st.step()) return st.column_int64(0);
  }
  Statement st = db.prepare(std::string("SELECT id FROM ") + table + " WHERE name = ?");
  st.bind(1, name_or_id);
  if (st.step()) return st.column_int64(0);
  return std::nullopt;
}

void check_unique_name(Connection& db, const char* table, const std::string& name, const std::string& field) {
  Statement st = db.prepare(std::string("SELECT 1 FROM ") + table + " WHERE name = ?");
  st.bind(1, name);
  if (st.step()) throw InputError(field, "'" + name + "' already exists");
}

void validate_psd(const Powder& p) {
  switch (p.psd_kind) {
    case PsdKind::mono: detail::require_positive(p.psd_diameter_m, "psd_diameter_m"); break;
    case PsdKind::gaussian:
      detail::require_positive(p.psd_mean_m, "psd_mean_m");
      detail::require_positive(p.psd_std_m, "psd_std_m");
      break;
    case PsdKind::lognormal:
      detail::require_positive(p.psd_geometric_mean_m, "psd_geometric_mean_m");
      if (!std::isfinite(p.psd_geometric_std) || !(p.psd_geometric_std > 1.0))
        throw InputError("psd_geometric_std", "must be > 1, got " + fmt_num(p.psd_geometric_std));
      break;
    case PsdKind::measured: {
      const auto& d = p.psd_table_diameter_m;
      const auto& c = p.psd_table_cumulative_percent;
      if (d.size() < 2 || d.size() != c.size())
        throw InputError("psd_table", "needs >= 2 (diameter, cumulative %) pairs of equal length, got " +
                                          std::to_string(d.size()) + " and " + std::to_string(c.size()));
      break;
    }
  }
  // The model's own checks (increasing table, 0..100 %, ...) are the reference.
  switch (p.psd_kind) {
    case PsdKind::mono: (void)model::SizeDistribution::mono(p.psd_diameter_m); break;
    case PsdKind::gaussian: (void)model::SizeDistribution::gaussian(p.psd_mean_m, p.psd_std_m); break;
    case PsdKind::lognormal:
      (void)model::SizeDistribution::lognormal(p.psd_geometric_mean_m, p.psd_geometric_std);
      break;
    case PsdKind::measured:
      (void)model::SizeDistribution::measured(p.psd_table_diameter_m, p.psd_table_cumulative_percent);
      break;
  }
}

Powder read_powder(Connection& db, std::int64_t id) {
  Statement st = db.prepare(
      "SELECT id, name, material_key, particle_density_kg_m3, particle_density_uncertainty_kg_m3, "
      "psd_kind, coalesce(psd_diameter_m, 0), coalesce(psd_mean_m, 0), coalesce(psd_std_m, 0), "
      "coalesce(psd_geometric_mean_m, 0), coalesce(psd_geometric_std, 0), note FROM powders WHERE id = ?");
  st.bind(1, id);
  st.step();
  Powder p;
  p.id = st.column_int64(0);
  p.name = st.column_text(1);
  p.material_key = st.column_text(2);
  p.particle_density_kg_m3 = st.column_double(3);
  p.particle_density_uncertainty_kg_m3 = st.column_double(4);
  p.psd_kind = psd_kind_from_string(st.column_text(5));
  p.psd_diameter_m = st.column_double(6);
  p.psd_mean_m = st.column_double(7);
  p.psd_std_m = st.column_double(8);
  p.psd_geometric_mean_m = st.column_double(9);
  p.psd_geometric_std = st.column_double(10);
  p.note = st.column_text(11);
  Statement pts = db.prepare(
      "SELECT diameter_m, cumulative_percent FROM powder_psd_points WHERE powder_id = ? ORDER BY diameter_m");
  pts.bind(1, id);
  while (pts.step()) {
    p.psd_table_diameter_m.push_back(pts.column_double(0));
    p.psd_table_cumulative_percent.push_back(pts.column_double(1));
  }
  return p;
}

Container read_container(Connection& db, std::int64_t id) {
  Statement st = db.prepare(
      "SELECT id, name, inner_diameter_m, height_m, diameter_tolerance_m, note FROM containers WHERE id = ?");
  st.bind(1, id);
  st.step();
  return Container{st.column_int64(0), st.column_text(1), st.column_double(2),
                   st.column_double(3), st.column_double(4), st.column_text(5)};
}

}  // namespace

std::string_view to_string(PsdKind kind) noexcept {
  switch (kind) {
    case PsdKind::mono: return "mono";
    case PsdKind::gaussian: return "gaussian";
    case PsdKind::lognormal: return "lognormal";
    case PsdKind::measured: return "measured";
  }
  return "mono";
}

PsdKind psd_kind_from_string(std::string_view text) {
  if (text == "mono") return PsdKind::mono;
  if (text == "gaussian") return PsdKind::gaussian;
  if (text == "lognormal") return PsdKind::lognormal;
  if (text == "measured") return PsdKind::measured;
  throw InputError("--psd", "expected mono|gaussian|lognormal|measured, got '" + std::string(text) + "'");
}

// ---- rigs ---------------------------------------------------------------------------------
std::int64_t add_rig(Connection& db, const Rig& rig) {
  detail::require_name(rig.name, "rig.name");
  if (rig.protocol_height_count < 1)
    throw InputError("rig.protocol_height_count", "must be >= 1, got " + std::to_string(rig.protocol_height_count));
  if (rig.table_count < 1) throw InputError("rig.table_count", "must be >= 1, got " + std::to_string(rig.table_count));
  for (std::size_t i = 0; i < rig.motors.size(); ++i) {
    const std::string f = "rig.motors[" + std::to_string(i) + "]";
    axis_text(rig.motors[i].axis, f + ".axis");
    detail::require_positive(rig.motors[i].rated_speed_rpm, f + ".rated_speed_rpm");
    detail::require_positive(rig.motors[i].rated_frequency_hz, f + ".rated_frequency_hz");
  }
  for (std::size_t i = 0; i < rig.calibration.size(); ++i) {
    const std::string f = "rig.calibration[" + std::to_string(i) + "]";
    axis_text(rig.calibration[i].axis, f + ".axis");
    detail::require_finite(rig.calibration[i].setting, f + ".setting");
    detail::require_non_negative(rig.calibration[i].amplitude_m, f + ".amplitude_m");
    detail::require_non_negative(rig.calibration[i].reference_load_kg, f + ".reference_load_kg");
  }
  Transaction tx(db);
  check_unique_name(db, "rigs", rig.name, "rig.name");
  Statement st = db.prepare("INSERT INTO rigs (name, protocol_height_count, table_count, note) VALUES (?, ?, ?, ?)");
  st.bind(1, rig.name).bind(2, rig.protocol_height_count).bind(3, rig.table_count).bind(4, rig.note);
  st.run();
  const std::int64_t id = db.last_insert_rowid();
  Statement m = db.prepare(
      "INSERT INTO rig_motors (rig_id, axis, rated_speed_rpm, rated_frequency_hz, note) VALUES (?, ?, ?, ?, ?)");
  for (const auto& motor : rig.motors) {
    m.bind(1, id).bind(2, std::string(1, motor.axis)).bind(3, motor.rated_speed_rpm)
        .bind(4, motor.rated_frequency_hz).bind(5, motor.note);
    m.run();
  }
  // The points given with the rig carry no date: one undated calibration per axis (valid from
  // the start; `rig calibrate-eccentric` adds dated ones beside it).
  for (const char axis : {'x', 'y', 'z'}) {
    std::vector<EccentricAxisPoint> points;
    for (const auto& p : rig.calibration)
      if (p.axis == axis) points.push_back({p.setting, p.amplitude_m, p.reference_load_kg});
    if (!points.empty()) detail::insert_eccentric_calibration(db, id, axis, std::nullopt, "", points);
  }
  tx.commit();
  return id;
}

std::optional<Rig> find_rig(Connection& db, const std::string& name_or_id) {
  const auto id = resolve(db, "rigs", name_or_id);
  if (!id) return std::nullopt;
  Statement st = db.prepare("SELECT id, name, protocol_height_count, table_count, note FROM rigs WHERE id = ?");
  st.bind(1, *id);
  st.step();
  Rig rig;
  rig.id = st.column_int64(0);
  rig.name = st.column_text(1);
  rig.protocol_height_count = static_cast<int>(st.column_int64(2));
  rig.table_count = static_cast<int>(st.column_int64(3));
  rig.note = st.column_text(4);
  Statement m = db.prepare(
      "SELECT axis, rated_speed_rpm, rated_frequency_hz, note FROM rig_motors WHERE rig_id = ? ORDER BY axis");
  m.bind(1, *id);
  while (m.step()) rig.motors.push_back({m.column_text(0).at(0), m.column_double(1), m.column_double(2), m.column_text(3)});
  rig.calibration = current_calibration_points(db, *id);
  return rig;
}

std::int64_t ensure_default_rig(Connection& db) {
  if (const auto rig = find_rig(db, cDefaultRig)) return rig->id;
  Rig rig;
  rig.name = cDefaultRig;
  rig.protocol_height_count = 10;  // paper Section 2.4: ten heights round the circumference
  rig.table_count = 3;             // top, middle, bottom carrying tables
  rig.note =
      "Three-axis powder-vibration rig of Yang et al., Materials 13, 4716 (2020). Motor data are an "
      "ASSUMED nameplate (2-pole induction motor, 2880 r/min at 50 Hz); the paper gives none.";
  const std::string assumed = "assumed nameplate, not published in the paper";
  rig.motors = {{'x', 2880.0, 50.0, assumed}, {'y', 2880.0, 50.0, assumed}, {'z', 2880.0, 50.0, assumed}};
  return add_rig(db, rig);
}

// ---- powders --------------------------------------------------------------------------------
std::int64_t add_powder(Connection& db, const Powder& input) {
  Powder p = input;
  detail::require_name(p.name, "powder.name");
  detail::require_name(p.material_key, "powder.material_key");
  // The catalogue names the material (and gives rho_p when none was measured).
  const auto& material = model::find_material(p.material_key);
  p.material_key = std::string(material.name);
  if (p.particle_density_kg_m3 == 0.0) p.particle_density_kg_m3 = material.density_kg_m3;
  detail::require_positive(p.particle_density_kg_m3, "powder.particle_density_kg_m3");
  detail::require_non_negative(p.particle_density_uncertainty_kg_m3, "powder.particle_density_uncertainty_kg_m3");
  validate_psd(p);

  Transaction tx(db);
  check_unique_name(db, "powders", p.name, "powder.name");
  Statement st = db.prepare(
      "INSERT INTO powders (name, material_key, particle_density_kg_m3, particle_density_uncertainty_kg_m3, "
      "psd_kind, psd_diameter_m, psd_mean_m, psd_std_m, psd_geometric_mean_m, psd_geometric_std, note) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, p.name).bind(2, p.material_key).bind(3, p.particle_density_kg_m3)
      .bind(4, p.particle_density_uncertainty_kg_m3).bind(5, to_string(p.psd_kind));
  for (int i = 6; i <= 10; ++i) st.bind_null(i);
  switch (p.psd_kind) {
    case PsdKind::mono: st.bind(6, p.psd_diameter_m); break;
    case PsdKind::gaussian: st.bind(7, p.psd_mean_m).bind(8, p.psd_std_m); break;
    case PsdKind::lognormal: st.bind(9, p.psd_geometric_mean_m).bind(10, p.psd_geometric_std); break;
    case PsdKind::measured: break;
  }
  st.bind(11, p.note);
  st.run();
  const std::int64_t id = db.last_insert_rowid();
  if (p.psd_kind == PsdKind::measured) {
    Statement pt = db.prepare(
        "INSERT INTO powder_psd_points (powder_id, diameter_m, cumulative_percent) VALUES (?, ?, ?)");
    for (std::size_t i = 0; i < p.psd_table_diameter_m.size(); ++i) {
      pt.bind(1, id).bind(2, p.psd_table_diameter_m[i]).bind(3, p.psd_table_cumulative_percent[i]);
      pt.run();
    }
  }
  tx.commit();
  return id;
}

std::optional<Powder> find_powder(Connection& db, const std::string& name_or_id) {
  const auto id = resolve(db, "powders", name_or_id);
  if (!id) return std::nullopt;
  return read_powder(db, *id);
}

std::vector<Powder> list_powders(Connection& db) {
  std::vector<std::int64_t> ids;
  Statement st = db.prepare("SELECT id FROM powders ORDER BY id");
  while (st.step()) ids.push_back(st.column_int64(0));
  std::vector<Powder> out;
  for (auto id : ids) out.push_back(read_powder(db, id));
  return out;
}

// ---- containers -----------------------------------------------------------------------------
std::int64_t add_container(Connection& db, const Container& c) {
  detail::require_name(c.name, "container.name");
  detail::require_positive(c.inner_diameter_m, "container.inner_diameter_m");
  detail::require_positive(c.height_m, "container.height_m");
  detail::require_non_negative(c.diameter_tolerance_m, "container.diameter_tolerance_m");
  Transaction tx(db);
  check_unique_name(db, "containers", c.name, "container.name");
  Statement st = db.prepare(
      "INSERT INTO containers (name, inner_diameter_m, height_m, diameter_tolerance_m, note) VALUES (?, ?, ?, ?, ?)");
  st.bind(1, c.name).bind(2, c.inner_diameter_m).bind(3, c.height_m).bind(4, c.diameter_tolerance_m).bind(5, c.note);
  st.run();
  const std::int64_t id = db.last_insert_rowid();
  tx.commit();
  return id;
}

std::optional<Container> find_container(Connection& db, const std::string& name_or_id) {
  const auto id = resolve(db, "containers", name_or_id);
  if (!id) return std::nullopt;
  return read_container(db, *id);
}

std::vector<Container> list_containers(Connection& db) {
  std::vector<std::int64_t> ids;
  Statement st = db.prepare("SELECT id FROM containers ORDER BY id");
  while (st.step()) ids.push_back(st.column_int64(0));
  std::vector<Container> out;
  for (auto id : ids) out.push_back(read_container(db, id));
  return out;
}

}  // namespace rigtwin::db
