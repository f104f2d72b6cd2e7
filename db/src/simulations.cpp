// Simulations: insert in one transaction, read back, settled beds, CSV export (see
// simulations.hpp; docs/schema.md lists every column).
#include "rigtwin/db/simulations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <set>

#include "rigtwin/db/schema.hpp"
#include "csv_cell.hpp"
#include "validate.hpp"

namespace rigtwin::db {

using detail::fmt_num;

namespace {

constexpr std::uint64_t cFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t cFnvPrime = 1099511628211ull;

std::uint64_t fnv1a(std::uint64_t h, std::string_view bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= cFnvPrime;
  }
  return h;
}

std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}


void require_row(Connection& db, const char* table, std::optional<std::int64_t> id, const char* field) {
  if (!id) return;
  Statement st = db.prepare(std::string("SELECT 1 FROM ") + table + " WHERE id = ?");
  st.bind(1, *id);
  if (!st.step()) throw InputError(field, std::string(table).substr(0, std::string(table).size() - 1) + " " +
                                              std::to_string(*id) + " not found");
}

void validate(Connection& db, const SimulationRecord& r) {
  detail::require_positive(r.dt_s, "dt_s");
  detail::require_non_negative(r.wall_s, "wall_s");
  if (r.threads < 1) throw InputError("threads", "must be >= 1, got " + std::to_string(r.threads));
  if (r.scene_text.empty()) throw InputError("scene_text", "must not be empty");
  if (r.code_version.empty()) throw InputError("code_version", "must not be empty");
  if (r.status != "complete" && r.status != "failed" && r.status != "aborted")
    throw InputError("status", "must be complete, failed or aborted, got '" + r.status + "'");
  if (r.particle_count < 0) throw InputError("particle_count", "must be >= 0");
  std::set<char> axes;
  for (const auto& m : r.motion) {
    if (m.axis != 'x' && m.axis != 'y' && m.axis != 'z')
      throw InputError("motion.axis", std::string("must be x, y or z, got '") + m.axis + "'");
    if (!axes.insert(m.axis).second) throw InputError("motion.axis", std::string("axis ") + m.axis + " given twice");
    detail::require_non_negative(m.amplitude_m, std::string("motion.") + m.axis + ".amplitude_m");
    detail::require_positive(m.frequency_hz, std::string("motion.") + m.axis + ".frequency_hz");
    detail::require_finite(m.phase_rad, std::string("motion.") + m.axis + ".phase_rad");
  }
  std::set<std::string> keys;
  for (const auto& v : r.results) {
    if (v.key.empty()) throw InputError("results", "a result has an empty key");
    if (!keys.insert(v.key).second) throw InputError("results." + v.key, "given twice");
  }
  for (const auto& s : r.series) {
    if (s.name.empty()) throw InputError("series", "a series has an empty name");
    if (s.t_s.size() != s.values.size())
      throw InputError("series." + s.name, std::to_string(s.t_s.size()) + " times for " +
                                               std::to_string(s.values.size()) + " values");
    for (const double t : s.t_s) detail::require_finite(t, "series." + s.name + ".t_s");
  }
  require_row(db, "experiments", r.experiment_id, "experiment_id");
  require_row(db, "powders", r.powder_id, "powder_id");
  require_row(db, "containers", r.container_id, "container_id");
}

constexpr const char* cSelect =
    "SELECT id, kind, experiment_id, powder_id, container_id, series_name, content_hash, scene_text, "
    "code_version, seed, threads, dt_s, coalesce(wall_s, 0), physics_json, status, particle_count, output_dir, "
    "created_at FROM simulations";

SimulationRecord read_row(Statement& st) {
  SimulationRecord r;
  r.id = st.column_int64(0);
  r.kind = simulation_kind_from_string(st.column_text(1));
  r.experiment_id = st.column_optional_int64(2);
  r.powder_id = st.column_optional_int64(3);
  r.container_id = st.column_optional_int64(4);
  r.series_name = st.column_text(5);
  r.content_hash = st.is_null(6) ? "" : st.column_text(6);
  r.scene_text = st.column_text(7);
  r.code_version = st.column_text(8);
  r.seed = st.column_int64(9);
  r.threads = static_cast<int>(st.column_int64(10));
  r.dt_s = st.column_double(11);
  r.wall_s = st.column_double(12);
  r.physics_json = st.column_text(13);
  r.status = st.column_text(14);
  r.particle_count = st.column_int64(15);
  r.output_dir = st.column_text(16);
  r.created_at = st.column_text(17);
  return r;
}

void load_details(Connection& db, SimulationRecord& r, bool with_series) {
  Statement m = db.prepare(
      "SELECT axis, amplitude_m, frequency_hz, phase_rad FROM simulation_motion WHERE simulation_id = ? ORDER BY axis");
  m.bind(1, r.id);
  while (m.step()) r.motion.push_back({m.column_text(0).at(0), m.column_double(1), m.column_double(2), m.column_double(3)});
  Statement v = db.prepare("SELECT key, value, unit FROM simulation_results WHERE simulation_id = ? ORDER BY key");
  v.bind(1, r.id);
  while (v.step()) {
    r.results.push_back({v.column_text(0), v.column_optional_double(1).value_or(std::numeric_limits<double>::quiet_NaN()),
                         v.column_text(2)});
  }
  if (!with_series) return;
  Statement s = db.prepare("SELECT name, t_s, value FROM simulation_series WHERE simulation_id = ? ORDER BY name, t_s, rowid");
  s.bind(1, r.id);
  while (s.step()) {
    const std::string name = s.column_text(0);
    if (r.series.empty() || r.series.back().name != name) r.series.push_back({name, {}, {}});
    r.series.back().t_s.push_back(s.column_double(1));
    r.series.back().values.push_back(s.column_optional_double(2).value_or(std::numeric_limits<double>::quiet_NaN()));
  }
}

// CSV cells: numbers shortest round-trip, text by csv_cell.hpp's rule.
using detail::csv_text;

std::string csv_num(std::optional<double> v) { return v && std::isfinite(*v) ? fmt_num(*v) : ""; }

}  // namespace

std::string_view to_string(SimulationKind kind) noexcept {
  switch (kind) {
    case SimulationKind::settle: return "settle";
    case SimulationKind::twin: return "twin";
    case SimulationKind::sweep: return "sweep";
  }
  return "twin";
}

SimulationKind simulation_kind_from_string(std::string_view text) {
  if (text == "settle") return SimulationKind::settle;
  if (text == "twin") return SimulationKind::twin;
  if (text == "sweep") return SimulationKind::sweep;
  throw InputError("kind", "expected settle, twin or sweep, got '" + std::string(text) + "'");
}

std::optional<double> SimulationRecord::result(std::string_view key) const {
  for (const auto& r : results) {
    if (r.key == key) return std::isfinite(r.value) ? std::optional<double>(r.value) : std::nullopt;
  }
  return std::nullopt;
}

std::string content_hash(std::initializer_list<std::string_view> parts) {
  std::uint64_t h = cFnvOffset;
  bool first = true;
  for (const std::string_view p : parts) {
    if (!first) h = fnv1a(h, "\n");
    h = fnv1a(h, p);
    first = false;
  }
  return hex16(h);
}

std::string file_content_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot read the file to hash it");
  std::uint64_t h = cFnvOffset;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h = fnv1a(h, std::string_view(buf, static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw InputError(path.string(), "read failed while hashing");
  return hex16(h);
}

std::int64_t insert_simulation(Connection& db, const SimulationRecord& r) {
  Transaction tx(db);
  validate(db, r);
  if (!r.content_hash.empty()) {
    if (const auto existing = find_simulation_by_hash(db, r.content_hash)) return *existing;  // rolls back: nothing to do
  }
  Statement ins = db.prepare(
      "INSERT INTO simulations (experiment_id, scene_text, code_version, seed, threads, dt_s, wall_s, physics_json, "
      "status, created_at, content_hash, kind, series_name, powder_id, container_id, particle_count, output_dir) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, r.experiment_id).bind(2, r.scene_text).bind(3, r.code_version).bind(4, r.seed).bind(5, r.threads);
  ins.bind(6, r.dt_s).bind(7, r.wall_s).bind(8, r.physics_json).bind(9, r.status);
  ins.bind(10, r.created_at.empty() ? utc_now_iso8601() : r.created_at);
  if (r.content_hash.empty()) {
    ins.bind_null(11);
  } else {
    ins.bind(11, r.content_hash);
  }
  ins.bind(12, to_string(r.kind)).bind(13, r.series_name).bind(14, r.powder_id).bind(15, r.container_id);
  ins.bind(16, r.particle_count).bind(17, r.output_dir);
  ins.run();
  const std::int64_t id = db.last_insert_rowid();
  Statement mot = db.prepare(
      "INSERT INTO simulation_motion (simulation_id, axis, amplitude_m, frequency_hz, phase_rad) VALUES (?, ?, ?, ?, ?)");
  for (const auto& m : r.motion) {
    mot.bind(1, id).bind(2, std::string(1, m.axis)).bind(3, m.amplitude_m).bind(4, m.frequency_hz).bind(5, m.phase_rad);
    mot.run();
  }
  Statement res = db.prepare("INSERT INTO simulation_results (simulation_id, key, value, unit) VALUES (?, ?, ?, ?)");
  for (const auto& v : r.results) {
    res.bind(1, id).bind(2, v.key).bind(3, detail::finite_or_null(v.value)).bind(4, v.unit);
    res.run();
  }
  Statement ser = db.prepare("INSERT INTO simulation_series (simulation_id, name, t_s, value) VALUES (?, ?, ?, ?)");
  for (const auto& s : r.series) {
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      ser.bind(1, id).bind(2, s.name).bind(3, s.t_s[i]).bind(4, detail::finite_or_null(s.values[i]));
      ser.run();
    }
  }
  tx.commit();
  return id;
}

std::optional<std::int64_t> find_simulation_by_hash(Connection& db, std::string_view hash) {
  Statement st = db.prepare("SELECT id FROM simulations WHERE content_hash = ?");
  st.bind(1, hash);
  if (!st.step()) return std::nullopt;
  return st.column_int64(0);
}

SimulationRecord get_simulation(Connection& db, std::int64_t id, bool with_series) {
  Statement st = db.prepare(std::string(cSelect) + " WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) throw InputError("--simulation", "simulation " + std::to_string(id) + " not found");
  SimulationRecord r = read_row(st);
  load_details(db, r, with_series);
  return r;
}

std::vector<SimulationRecord> list_simulations(Connection& db, const SimulationFilter& f) {
  Statement st = db.prepare(std::string(cSelect) +
                            " WHERE (?1 IS NULL OR experiment_id = ?1) AND (?2 IS NULL OR powder_id = ?2)"
                            " AND (?3 IS NULL OR container_id = ?3) AND (?4 IS NULL OR kind = ?4)"
                            " AND (?5 IS NULL OR series_name = ?5) ORDER BY id");
  st.bind(1, f.experiment_id).bind(2, f.powder_id).bind(3, f.container_id);
  if (f.kind) {
    st.bind(4, to_string(*f.kind));
  } else {
    st.bind_null(4);
  }
  st.bind(5, f.series_name);
  std::vector<SimulationRecord> out;
  while (st.step()) out.push_back(read_row(st));
  for (auto& r : out) load_details(db, r, false);
  return out;
}

std::optional<SettledBed> find_settled_bed(Connection& db, std::string_view scene_hash) {
  Statement st = db.prepare(
      "SELECT id, scene_hash, powder_id, container_id, simulation_id, checkpoint_path, checkpoint_hash, "
      "checkpoint_bytes, particle_count, created_at FROM settled_beds WHERE scene_hash = ?");
  st.bind(1, scene_hash);
  if (!st.step()) return std::nullopt;
  SettledBed b;
  b.id = st.column_int64(0);
  b.scene_hash = st.column_text(1);
  b.powder_id = st.column_optional_int64(2);
  b.container_id = st.column_optional_int64(3);
  b.simulation_id = st.column_optional_int64(4);
  b.checkpoint_path = st.column_text(5);
  b.checkpoint_hash = st.column_text(6);
  b.checkpoint_bytes = st.column_int64(7);
  b.particle_count = st.column_int64(8);
  b.created_at = st.column_text(9);
  return b;
}

std::int64_t put_settled_bed(Connection& db, const SettledBed& b) {
  if (b.scene_hash.empty()) throw InputError("scene_hash", "must not be empty");
  if (b.checkpoint_path.empty()) throw InputError("checkpoint_path", "must not be empty");
  if (b.checkpoint_bytes <= 0) throw InputError("checkpoint_bytes", "must be > 0");
  if (b.particle_count <= 0) throw InputError("particle_count", "must be > 0");
  Transaction tx(db);
  require_row(db, "powders", b.powder_id, "powder_id");
  require_row(db, "containers", b.container_id, "container_id");
  Statement del = db.prepare("DELETE FROM settled_beds WHERE scene_hash = ?");
  del.bind(1, b.scene_hash);
  del.run();
  Statement ins = db.prepare(
      "INSERT INTO settled_beds (scene_hash, powder_id, container_id, simulation_id, checkpoint_path, checkpoint_hash, "
      "checkpoint_bytes, particle_count, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, b.scene_hash).bind(2, b.powder_id).bind(3, b.container_id).bind(4, b.simulation_id);
  ins.bind(5, b.checkpoint_path).bind(6, b.checkpoint_hash).bind(7, b.checkpoint_bytes).bind(8, b.particle_count);
  ins.bind(9, b.created_at.empty() ? utc_now_iso8601() : b.created_at);
  ins.run();
  const std::int64_t id = db.last_insert_rowid();
  tx.commit();
  return id;
}

void export_simulations_csv(Connection& db, std::ostream& out, const std::vector<std::int64_t>& ids) {
  std::vector<SimulationRecord> sims;
  if (ids.empty()) {
    sims = list_simulations(db);
  } else {
    for (const std::int64_t id : ids) sims.push_back(get_simulation(db, id, false));
  }
  std::map<std::string, std::string> units;  // result key -> unit; sorted columns
  for (const auto& s : sims)
    for (const auto& r : s.results) units.emplace(r.key, r.unit);
  out << "simulation_id,kind,series_name,experiment_id,powder_id,container_id,particle_count,threads,dt_s,wall_s,"
         "seed,code_version,content_hash,created_at";
  for (const char a : {'x', 'y', 'z'})
    out << ',' << a << "_amplitude_m," << a << "_frequency_hz," << a << "_phase_rad";
  for (const auto& [key, unit] : units) out << ',' << key;  // result keys name their unit (bed_height_m)
  out << '\n';
  auto opt = [](std::optional<std::int64_t> v) { return v ? std::to_string(*v) : std::string(); };
  for (const auto& s : sims) {
    out << s.id << ',' << to_string(s.kind) << ',' << csv_text(s.series_name) << ',' << opt(s.experiment_id) << ','
        << opt(s.powder_id) << ',' << opt(s.container_id) << ',' << s.particle_count << ',' << s.threads << ','
        << fmt_num(s.dt_s) << ',' << fmt_num(s.wall_s) << ',' << s.seed << ',' << csv_text(s.code_version) << ','
        << s.content_hash << ',' << s.created_at;
    for (const char a : {'x', 'y', 'z'}) {
      const auto it = std::find_if(s.motion.begin(), s.motion.end(), [a](const auto& m) { return m.axis == a; });
      if (it == s.motion.end()) {
        out << ",,,";
      } else {
        out << ',' << fmt_num(it->amplitude_m) << ',' << fmt_num(it->frequency_hz) << ',' << fmt_num(it->phase_rad);
      }
    }
    for (const auto& [key, unit] : units) out << ',' << csv_num(s.result(key));
    out << '\n';
  }
}

void export_simulation_series_csv(Connection& db, std::int64_t id, std::ostream& out) {
  const SimulationRecord s = get_simulation(db, id, true);
  // Union of the sample times; each series fills the rows it has (they share the run's checks).
  std::map<double, std::map<std::string, double>> rows;
  for (const auto& ser : s.series)
    for (std::size_t i = 0; i < ser.t_s.size(); ++i) rows[ser.t_s[i]][ser.name] = ser.values[i];
  out << "t_s";
  for (const auto& ser : s.series) out << ',' << ser.name;
  out << '\n';
  for (const auto& [t, cells] : rows) {
    out << fmt_num(t);
    for (const auto& ser : s.series) {
      const auto it = cells.find(ser.name);
      out << ',' << (it == cells.end() ? std::string() : csv_num(it->second));
    }
    out << '\n';
  }
}

}  // namespace rigtwin::db
