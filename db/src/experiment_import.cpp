// The sheet import of rigtwin/db/experiment_import.hpp: header -> columns, each row -> an
// ExperimentInput (lab units -> SI), checked and stored through add_experiment inside one
// transaction whose savepoints keep a bad row from leaving anything behind.
#include "rigtwin/db/experiment_import.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <ostream>
#include <string_view>
#include <utility>

#include "csv_reader.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"
#include "validate.hpp"

namespace rigtwin::db {

namespace {

constexpr std::array<const char*, 3> cImportAxes = {"x", "y", "z"};

/// A header cell's meaning: a named column, or the k-th (0-based) height of a phase.
struct SheetColumn {
  std::string name;
  int height_index = -1;  ///< >= 0 for height_<phase>_<k>_mm
  bool after = false;     ///< which phase that height belongs to
  std::string label;      ///< "mass_g (E)" for messages
};

std::string height_column(bool after, std::size_t k) {
  return std::string("height_") + (after ? "after_" : "before_") + std::to_string(k + 1) + "_mm";
}

/// The import's column for a field name of add_experiment's errors ("heights_after_m[2]" ->
/// "height_after_3_mm").
std::string column_of_field(const std::string& field) {
  static const std::map<std::string, std::string> cNames = {
      {"powder_mass_kg", "mass_g"},         {"balance_resolution_kg", "balance_resolution_g"},
      {"vibration_duration_s", "duration_s"}, {"inverter_frequency_x_hz", "inverter_hz_x"},
      {"inverter_frequency_y_hz", "inverter_hz_y"}, {"inverter_frequency_z_hz", "inverter_hz_z"},
      {"eccentric_setting_x", "eccentric_x"}, {"eccentric_setting_y", "eccentric_y"},
      {"eccentric_setting_z", "eccentric_z"}, {"performed_at", "time"}};
  for (const bool after : {false, true}) {
    const std::string root = after ? "heights_after_m" : "heights_before_m";
    if (field == root) return std::string("height_") + (after ? "after" : "before") + "_*_mm";
    if (field.starts_with(root + "[")) {
      const auto k = model::parse_integer(std::string_view(field).substr(root.size() + 1, field.size() - root.size() - 2));
      if (k) return height_column(after, static_cast<std::size_t>(*k));
    }
  }
  const auto it = cNames.find(field);
  return it == cNames.end() ? field : it->second;
}

/// The message of an InputError without its "where: " prefix.
std::string message_of(const InputError& e) {
  std::string what = e.what();
  const std::string prefix = e.where() + ": ";
  return what.starts_with(prefix) ? what.substr(prefix.size()) : what;
}

struct Header {
  std::vector<SheetColumn> columns;
  std::map<std::string, std::size_t> index;  ///< name -> cell index
};

/// "height_before_3_mm" -> (after = false, "3"); std::nullopt for any other name. (By hand, not
/// std::regex: GCC 12's <regex> trips -Wmaybe-uninitialized under the sanitizers' flags.)
std::optional<std::pair<bool, std::string>> height_column_parts(std::string_view name) {
  for (const bool after : {false, true}) {
    const std::string_view prefix = after ? "height_after_" : "height_before_";
    constexpr std::string_view cSuffix = "_mm";
    if (name.size() <= prefix.size() + cSuffix.size() || !name.starts_with(prefix) || !name.ends_with(cSuffix)) continue;
    const std::string_view k = name.substr(prefix.size(), name.size() - prefix.size() - cSuffix.size());
    if (k.empty() || k.find_first_not_of("0123456789") != std::string_view::npos) continue;
    return std::make_pair(after, std::string(k));
  }
  return std::nullopt;
}

Header read_header(const detail::CsvRecord& rec, const std::string& file) {
  const std::string where = file + ":" + std::to_string(rec.line);
  std::map<std::string, bool> known;
  for (const auto& c : import_columns(1)) known[c.name] = c.required;
  Header h;
  std::array<std::vector<int>, 2> heights;
  for (std::size_t i = 0; i < rec.cells.size(); ++i) {
    const std::string& name = rec.cells[i];
    SheetColumn col{name, -1, false, name + " (" + detail::column_letters(i) + ")"};
    if (name.empty() && i + 1 == rec.cells.size() && i > 0) break;  // a trailing delimiter
    if (const auto parts = height_column_parts(name)) {
      const auto k = model::parse_integer(parts->second);
      if (!k || *k < 1 || *k > 1000)
        throw InputError(where, "column " + detail::column_letters(i) + " '" + name + "': heights are numbered from 1");
      col.after = parts->first;
      col.height_index = static_cast<int>(*k - 1);
      heights[col.after ? 1 : 0].push_back(col.height_index);
    } else if (!known.contains(name)) {
      std::string list;
      for (const auto& c : import_columns(1)) list += (list.empty() ? "" : ", ") + c.name;
      throw InputError(where, "column " + detail::column_letters(i) + " '" + name + "': unknown column (expected " +
                                  list.substr(0, list.find("height_before_1_mm")) +
                                  "height_before_K_mm, height_after_K_mm, ...; see `rigtwin experiment import --template`)");
    }
    if (h.index.contains(name))
      throw InputError(where, "column " + detail::column_letters(i) + " '" + name + "' appears twice (also column " +
                                  detail::column_letters(h.index[name]) + ")");
    h.index[name] = i;
    h.columns.push_back(std::move(col));
  }
  for (const auto& [name, required] : known)
    if (required && !h.index.contains(name) && name != "height_before_1_mm")
      throw InputError(where, "missing column '" + name + "' (see `rigtwin experiment import --template`)");
  for (int phase = 0; phase < 2; ++phase) {
    std::sort(heights[static_cast<std::size_t>(phase)].begin(), heights[static_cast<std::size_t>(phase)].end());
    const auto& hs = heights[static_cast<std::size_t>(phase)];
    for (std::size_t k = 0; k < hs.size(); ++k)
      if (hs[k] != static_cast<int>(k))
        throw InputError(where, "missing column '" + height_column(phase == 1, k) + "' (heights are numbered 1, 2, ... without a gap)");
    if (phase == 0 && hs.empty()) throw InputError(where, "missing column 'height_before_1_mm' (and the further heights)");
  }
  return h;
}

/// One row turned into an input, with its cell problems; `key` is the row's values as text.
struct ParsedRow {
  ExperimentInput input;
  std::string key;
  std::vector<ImportProblem> problems;
};

ParsedRow parse_row(const Header& h, const detail::CsvRecord& rec, char delimiter) {
  ParsedRow r;
  const auto problem = [&](const SheetColumn& c, std::string message) {
    r.problems.push_back({rec.line, c.label, std::move(message)});
  };
  if (rec.cells.size() > h.columns.size())
    for (std::size_t i = h.columns.size(); i < rec.cells.size(); ++i)
      if (!rec.cells[i].empty()) {
        r.problems.push_back({rec.line, "", "the row has a value in column " + detail::column_letters(i) +
                                                ", past the header's " + std::to_string(h.columns.size()) + " columns"});
        break;
      }
  ExperimentInput& in = r.input;
  in.balance_resolution_kg = 1e-5;
  std::array<std::vector<std::optional<double>>, 2> heights;
  std::map<std::string, std::string> key;
  for (std::size_t i = 0; i < h.columns.size(); ++i) {
    const SheetColumn& c = h.columns[i];
    const std::string cell = i < rec.cells.size() ? rec.cells[i] : std::string();
    const auto number = [&](double scale) -> std::optional<double> {
      if (cell.empty()) return std::nullopt;
      const auto v = detail::sheet_number(cell, delimiter);
      if (!v) problem(c, "expected a number, got '" + cell + "'");
      return v ? std::optional<double>(*v * scale) : std::nullopt;
    };
    if (c.height_index >= 0) {
      auto& hs = heights[c.after ? 1 : 0];
      if (hs.size() <= static_cast<std::size_t>(c.height_index)) hs.resize(static_cast<std::size_t>(c.height_index) + 1);
      hs[static_cast<std::size_t>(c.height_index)] = number(1e-3);
      continue;
    }
    const std::string& n = c.name;
    if (n == "powder" || n == "container") {
      if (cell.empty()) problem(c, "required: a " + n + " name or id (see `rigtwin " + n + " list`)");
      (n == "powder" ? in.powder : in.container) = cell;
    } else if (n == "rig") {
      if (!cell.empty()) in.rig = cell;
    } else if (n == "table") {
      if (!cell.empty()) {
        try {
          in.table = carrying_table_from_string(cell);
        } catch (const InputError& e) {
          problem(c, message_of(e));
        }
      }
    } else if (n == "mass_g") {
      if (cell.empty()) problem(c, "required: the powder mass poured in (g)");
      if (const auto v = number(1e-3)) in.powder_mass_kg = *v;
    } else if (n == "balance_resolution_g") {
      if (const auto v = number(1e-3)) in.balance_resolution_kg = *v;
    } else if (n == "duration_s") {
      if (const auto v = number(1.0)) in.vibration_duration_s = *v;
    } else if (n == "operator") {
      in.operator_name = cell;
    } else if (n == "note") {
      in.note = cell;
    } else if (n == "time") {
      if (!cell.empty()) {
        try {
          in.performed_at = normalize_utc_time(cell, n);
        } catch (const InputError& e) {
          problem(c, message_of(e));
        }
      }
    } else {
      for (std::size_t a = 0; a < 3; ++a) {
        if (n == std::string("inverter_hz_") + cImportAxes[a]) {
          if (const auto v = number(1.0)) in.inverter_frequency_hz[a] = *v;
        } else if (n == std::string("eccentric_") + cImportAxes[a]) {
          if (const auto v = number(1.0)) in.eccentric_setting[a] = *v;
        }
      }
    }
  }
  // Heights: the measured ones first; an empty cell between two readings is a slip, not fewer
  // readings (the rig's count is checked by add_experiment).
  for (int phase = 0; phase < 2; ++phase) {
    const auto& hs = heights[static_cast<std::size_t>(phase)];
    auto& out = phase == 0 ? in.heights_before_m : in.heights_after_m;
    std::size_t last = 0;
    for (std::size_t k = 0; k < hs.size(); ++k)
      if (hs[k]) last = k + 1;
    for (std::size_t k = 0; k < last; ++k) {
      if (hs[k]) {
        out.push_back(*hs[k]);
      } else {
        const std::string col = height_column(phase == 1, k);
        const auto it = h.index.find(col);
        const std::string cell = it->second < rec.cells.size() ? rec.cells[it->second] : std::string();
        if (cell.empty())
          r.problems.push_back({rec.line, h.columns[it->second].label, "empty between measured heights"});
      }
    }
    if (phase == 0 && last == 0 && std::none_of(r.problems.begin(), r.problems.end(), [](const ImportProblem& p) {
          return p.column.starts_with("height_before_");
        }))
      r.problems.push_back({rec.line, h.columns[h.index.at("height_before_1_mm")].label,
                            "required: the bed heights before vibration (mm)"});
  }
  // The row's identity: its values, not its text ("12.50" and "12.5" are one row).
  using detail::fmt_num;
  std::string k = "powder=" + in.powder + "\x1f" "container=" + in.container + "\x1f" "rig=" + in.rig + "\x1f" "table=" +
                  std::string(model::to_string(in.table)) + "\x1f" "mass_kg=" + fmt_num(in.powder_mass_kg) +
                  "\x1f" "balance_kg=" + fmt_num(in.balance_resolution_kg) + "\x1f" "before_m=";
  for (double v : in.heights_before_m) k += fmt_num(v) + ";";
  k += "\x1f" "after_m=";
  for (double v : in.heights_after_m) k += fmt_num(v) + ";";
  for (std::size_t a = 0; a < 3; ++a)
    k += std::string("\x1f") + "inverter_hz_" + cImportAxes[a] + "=" + fmt_num(in.inverter_frequency_hz[a]) +
         "\x1f" "eccentric_" + cImportAxes[a] + "=" + fmt_num(in.eccentric_setting[a]);
  k += "\x1f" "duration_s=" + fmt_num(in.vibration_duration_s) + "\x1f" "operator=" + in.operator_name + "\x1f" "note=" +
       in.note + "\x1f" "time=" + in.performed_at;
  r.key = std::move(k);
  return r;
}

std::optional<std::int64_t> imported_as(Connection& db, const std::string& key) {
  Statement st = db.prepare("SELECT experiment_id FROM experiment_imports WHERE row_key = ?");
  st.bind(1, key);
  if (!st.step()) return std::nullopt;
  return st.column_int64(0);
}

}  // namespace

std::vector<ImportColumn> import_columns(int heights_per_phase) {
  std::vector<ImportColumn> c = {
      {"powder", true, "powder name or id (rigtwin powder list)"},
      {"container", true, "container name or id (rigtwin container list)"},
      {"rig", false, "rig name or id; empty: yang2020, the paper's rig"},
      {"table", false, "carrying table top|middle|bottom; empty: top"},
      {"mass_g", true, "powder mass poured in (g)"},
      {"balance_resolution_g", false, "balance resolution (g); empty: 0.01"},
  };
  for (int k = 0; k < heights_per_phase; ++k)
    c.push_back({height_column(false, static_cast<std::size_t>(k)), k == 0,
                 "bed height before vibration, reading " + std::to_string(k + 1) + " (mm)"});
  for (int k = 0; k < heights_per_phase; ++k)
    c.push_back({height_column(true, static_cast<std::size_t>(k)), false,
                 "bed height after vibration, reading " + std::to_string(k + 1) + " (mm); all empty: not measured"});
  for (const char* a : cImportAxes)
    c.push_back({std::string("inverter_hz_") + a, false, std::string("inverter frequency of the ") + a + " motor (Hz); empty: 0 (off)"});
  for (const char* a : cImportAxes)
    c.push_back({std::string("eccentric_") + a, false, std::string("eccentric-block setting of the ") + a + " motor; empty: 0"});
  c.push_back({"duration_s", false, "vibration duration (s); empty: 0"});
  c.push_back({"operator", false, "who ran it"});
  c.push_back({"note", false, "free text (quote it if it holds the delimiter)"});
  c.push_back({"time", false, "when it was done: YYYY-MM-DD[ HH:MM[:SS]] UTC, or ISO 8601 with an offset; empty: the import's time"});
  return c;
}

void write_import_template(std::ostream& out, int heights_per_phase) {
  out << "# rigtwin experiment sheet: one row per experiment; import with\n"
         "#   rigtwin experiment import --db lab.db sheet.csv [--dry-run]\n"
         "# Delimiter ',' (or ';' / tab, then a decimal comma is accepted). Lines starting with '#'\n"
         "# before the header are ignored. Columns (* required):\n";
  std::string header;
  for (const auto& c : import_columns(heights_per_phase)) {
    out << "#   " << c.name << (c.required ? " *" : "") << ": " << c.description << '\n';
    header += (header.empty() ? "" : ",") + c.name;
  }
  out << header << '\n';
}

std::size_t ImportResult::added() const {
  return static_cast<std::size_t>(std::count_if(rows.begin(), rows.end(), [](const ImportedRow& r) { return !r.already_imported; }));
}
std::size_t ImportResult::skipped() const { return rows.size() - added(); }

ImportResult import_experiments_csv(Connection& db, std::istream& in, const std::string& file, bool dry_run) {
  ImportResult result;
  result.file = file;
  result.dry_run = dry_run;
  detail::CsvReader reader(in, file);
  std::optional<detail::CsvRecord> rec;
  // '#' lines and blank rows before the header are the template's notes.
  while ((rec = reader.next()) && (rec->blank() || (!rec->cells.empty() && rec->cells[0].starts_with("#")))) {
  }
  if (!rec) throw InputError(file, "no header row (expected the columns of `rigtwin experiment import --template`)");
  const Header header = read_header(*rec, file);
  const std::string imported_at = utc_now_iso8601();

  Transaction tx(db);
  std::map<std::string, std::size_t> seen;  // row key -> line, for duplicates within the sheet
  while ((rec = reader.next())) {
    if (rec->blank()) continue;
    ParsedRow row = parse_row(header, *rec, reader.delimiter());
    if (!row.problems.empty()) {
      for (auto& p : row.problems) result.problems.push_back(std::move(p));
      continue;
    }
    if (const auto it = seen.find(row.key); it != seen.end()) {
      result.problems.push_back({rec->line, "", "the same experiment as row " + std::to_string(it->second) +
                                                    " (every value equal): remove one"});
      continue;
    }
    seen.emplace(row.key, rec->line);
    if (const auto id = imported_as(db, row.key)) {
      result.rows.push_back({rec->line, *id, true});
      continue;
    }
    try {
      Transaction one(db);  // a savepoint: a row that fails leaves nothing
      const std::int64_t id = add_experiment(db, row.input);
      Statement st = db.prepare(
          "INSERT INTO experiment_imports (experiment_id, row_key, source_file, source_line, imported_at) "
          "VALUES (?, ?, ?, ?, ?)");
      st.bind(1, id).bind(2, row.key).bind(3, file).bind(4, static_cast<std::int64_t>(rec->line)).bind(5, imported_at);
      st.run();
      one.commit();
      result.rows.push_back({rec->line, dry_run ? 0 : id, false});
    } catch (const InputError& e) {
      const std::string col = column_of_field(e.where());
      const auto it = header.index.find(col);
      result.problems.push_back(
          {rec->line, it == header.index.end() ? col : header.columns[it->second].label, message_of(e)});
    }
  }
  if (!result.problems.empty()) {
    result.rows.clear();
    tx.rollback();
  } else if (dry_run) {
    tx.rollback();
  } else {
    tx.commit();
  }
  return result;
}

}  // namespace rigtwin::db
