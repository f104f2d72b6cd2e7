// `rigtwin experiment import|edit|delete|history` (issue 18 "The lab's daily work"): a lab's sheet
// into the store with every row checked first (db/experiment_import.hpp), and edits and
// deletions that keep an audit record (db/experiment_audit.hpp). Bad input: one line per problem
// naming row and column or flag, exit 2, nothing stored.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "experiment_cli.hpp"
#include "rigtwin/db/experiment_audit.hpp"
#include "rigtwin/db/experiment_import.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

constexpr std::array<const char*, 3> cEditAxes = {"x", "y", "z"};

struct EditArgs {
  std::string db = cDefaultDbFile;
  std::string id, file, out, reason;
  bool dry_run = false, json = false, force = false, cascade = false, template_sheet = false;
  int heights_per_phase = 10;
  // edit: empty = unchanged
  std::string rig, powder, container, mass_g, balance_resolution_g, heights_before_mm, heights_after_mm;
  std::array<std::string, 3> inverter_hz, eccentric;
  std::string table, duration_s, operator_name, note, time;
  bool operator_given = false, note_given = false;
};

std::string id_list(const std::vector<std::int64_t>& ids) {
  std::string s;
  for (auto i : ids) s += (s.empty() ? "" : ", ") + std::to_string(i);
  return s;
}

// ---- import -------------------------------------------------------------------------------

void write_template(const EditArgs& a) {
  if (a.heights_per_phase < 1 || a.heights_per_phase > 100)
    throw InputError("--heights-per-phase", "expected 1 to 100 readings, got " + std::to_string(a.heights_per_phase));
  int heights = a.heights_per_phase;
  if (!a.rig.empty()) {  // the rig's own protocol: as many height columns as it asks for
    with_db_errors([&] {
      auto conn = open_db_for_read(a.db);
      const auto rig = db::find_rig(conn, a.rig);
      if (!rig) throw InputError("--rig", "no rig '" + a.rig + "' (see `rigtwin rig list`)");
      heights = rig->protocol_height_count;
    });
  }
  if (a.out.empty() || a.out == "-") {
    db::write_import_template(std::cout, heights);
    return;
  }
  if (std::filesystem::exists(a.out) && !a.force)
    throw InputError("--out", "'" + a.out + "' exists (pass --force to replace it)");
  const std::string tmp = a.out + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("--out", "cannot write '" + a.out + "'");
    db::write_import_template(f, heights);
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw InputError("--out", "writing '" + a.out + "' failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, a.out, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError("--out", "cannot write '" + a.out + "': " + ec.message());
  }
}

void run_import(const EditArgs& a) {
  if (a.template_sheet) {
    write_template(a);
    return;
  }
  if (!a.out.empty() || !a.rig.empty() || a.force)
    throw InputError(!a.out.empty() ? "--out" : (!a.rig.empty() ? "--rig" : "--force"),
                     "only with --template (an import writes to --db; the sheet's rows name their rig)");
  if (a.file.empty()) throw InputError("FILE", "required: the sheet to import (CSV; `--template` writes an empty one)");
  std::ifstream f(a.file, std::ios::binary);
  if (!f) throw InputError("FILE", "cannot read '" + a.file + "'");
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    const db::ImportResult r = db::import_experiments_csv(conn, f, a.file, a.dry_run);
    if (!r.problems.empty()) {
      std::size_t rows = 0, last = 0;
      for (const auto& p : r.problems) {
        rows += p.line != last;
        last = p.line;
      }
      if (a.json) {
        nlohmann::ordered_json j;
        j["file"] = r.file;
        auto& ps = j["problems"] = nlohmann::ordered_json::array();
        for (const auto& p : r.problems) ps.push_back({{"line", p.line}, {"column", p.column}, {"message", p.message}});
        print_json(j);
      }
      for (const auto& p : r.problems)
        std::cerr << fmt::format("{}:{}: {}{}\n", r.file, p.line, p.column.empty() ? "" : p.column + ": ", p.message);
      throw InputError(a.file, fmt::format("{} problem{} in {} row{}; nothing imported", r.problems.size(),
                                           r.problems.size() == 1 ? "" : "s", rows, rows == 1 ? "" : "s"));
    }
    if (a.json) {
      nlohmann::ordered_json j;
      j["file"] = r.file;
      j["dry_run"] = r.dry_run;
      j["added"] = r.added();
      j["already_imported"] = r.skipped();
      auto& rows = j["rows"] = nlohmann::ordered_json::array();
      for (const auto& row : r.rows) {
        nlohmann::ordered_json o;
        o["line"] = row.line;
        o["status"] = row.already_imported ? "already_imported" : (r.dry_run ? "would_add" : "added");
        if (row.experiment_id > 0) o["experiment_id"] = row.experiment_id;
        rows.push_back(std::move(o));
      }
      print_json(j);
      return;
    }
    std::vector<std::int64_t> added, old;
    for (const auto& row : r.rows) (row.already_imported ? old : added).push_back(row.experiment_id);
    if (r.dry_run)
      std::cout << fmt::format("{}: {} rows checked: {} would be added, {} already imported; nothing stored (--dry-run)\n",
                               r.file, r.rows.size(), added.size(), old.size());
    else
      std::cout << fmt::format("{}: {} rows: {} added{}{}\n", r.file, r.rows.size(), added.size(),
                               added.empty() ? "" : " as experiments " + id_list(added),
                               old.empty() ? "" : fmt::format(", {} already imported (experiments {})", old.size(), id_list(old)));
  });
}

// ---- edit -----------------------------------------------------------------------------------

std::string require_reason(const EditArgs& a) {
  if (a.reason.empty()) throw InputError("--reason", "required: why (kept in the experiment's audit record)");
  return a.reason;
}

void print_stale(const db::ExperimentDependents& d, std::int64_t id) {
  if (!d.twin_predictions.empty())
    spdlog::warn("experiment {}: twin predictions {} were made from the old values (rerun `rigtwin twin run --experiment {}`)",
                 id, id_list(d.twin_predictions), id);
  if (!d.calibrations.empty())
    spdlog::warn("experiment {}: calibrations {} were fitted to the old values (rerun `rigtwin calibrate`)", id,
                 id_list(d.calibrations));
}

nlohmann::ordered_json audit_json(const db::AuditEntry& e) {
  nlohmann::ordered_json j;
  j["audit_id"] = e.id;
  j["experiment_id"] = e.experiment_id;
  j["action"] = e.action;
  j["field"] = e.field;
  j["old_value"] = e.old_value ? nlohmann::ordered_json(*e.old_value) : nlohmann::ordered_json();
  j["new_value"] = e.new_value ? nlohmann::ordered_json(*e.new_value) : nlohmann::ordered_json();
  j["reason"] = e.reason;
  j["changed_at"] = e.changed_at;
  return j;
}

void run_edit(const EditArgs& a) {
  if (a.id.empty()) throw InputError("ID", "required: the experiment id (see `rigtwin experiment list`)");
  const auto id = parse_experiment_id(a.id, "ID");
  const std::string reason = require_reason(a);
  with_db_errors([&] {
    auto conn = open_db_for_write(a.db);
    db::Experiment old;
    try {
      old = db::get_experiment(conn, id);
    } catch (const InputError& e) {
      throw InputError("ID", error_message_of(e));
    }
    db::ExperimentInput in = db::input_of(old);
    if (!a.rig.empty()) in.rig = a.rig;
    if (!a.powder.empty()) in.powder = a.powder;
    if (!a.container.empty()) in.container = a.container;
    if (!a.mass_g.empty()) in.powder_mass_kg = require_positive(parse_number(a.mass_g, "--mass-g"), "--mass-g") * 1e-3;
    if (!a.balance_resolution_g.empty())
      in.balance_resolution_kg =
          require_non_negative(parse_number(a.balance_resolution_g, "--balance-resolution-g"), "--balance-resolution-g") * 1e-3;
    if (!a.heights_before_mm.empty()) in.heights_before_m = parse_heights_mm(a.heights_before_mm, "--heights-before-mm");
    if (!a.heights_after_mm.empty()) in.heights_after_m = parse_heights_mm(a.heights_after_mm, "--heights-after-mm");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string hz = std::string("--inverter-hz-") + cEditAxes[i];
      if (!a.inverter_hz[i].empty()) in.inverter_frequency_hz[i] = require_non_negative(parse_number(a.inverter_hz[i], hz), hz);
      if (!a.eccentric[i].empty())
        in.eccentric_setting[i] = parse_number(a.eccentric[i], std::string("--eccentric-") + cEditAxes[i]);
    }
    if (!a.table.empty()) in.table = db::carrying_table_from_string(a.table);
    if (!a.duration_s.empty())
      in.vibration_duration_s = require_non_negative(parse_number(a.duration_s, "--duration-s"), "--duration-s");
    if (a.operator_given) in.operator_name = a.operator_name;
    if (a.note_given) in.note = a.note;
    if (!a.time.empty()) in.performed_at = a.time;
    db::EditResult r;
    try {
      r = db::update_experiment(conn, id, in, reason);
    } catch (const InputError& e) {
      throw InputError(experiment_flag_for(e.where()), error_message_of(e));
    }
    const db::Experiment now = db::get_experiment(conn, id);
    if (a.json) {
      nlohmann::ordered_json j;
      j["experiment_id"] = id;
      auto& ch = j["changes"] = nlohmann::ordered_json::array();
      for (const auto& c : r.changes) ch.push_back(audit_json(c));
      auto& ph = j["packing_density"] = nlohmann::ordered_json::object();
      for (const auto& p : now.phases)
        ph[p.phase] = {{"value", p.density.packing_density}, {"u", p.density.standard_uncertainty}};
      j["stale_twin_predictions"] = r.dependents.twin_predictions;
      j["stale_calibrations"] = r.dependents.calibrations;
      print_json(j);
    } else if (r.changes.empty()) {
      std::cout << fmt::format("experiment {}: nothing to change (the values given are the stored ones)\n", id);
    } else {
      std::cout << fmt::format("experiment {}: {} field{} changed (audit: `rigtwin experiment history {}`)\n", id,
                               r.changes.size(), r.changes.size() == 1 ? "" : "s", id);
      for (const auto& c : r.changes)
        std::cout << fmt::format("  {}: {} -> {}\n", c.field, c.old_value.value_or(""), c.new_value.value_or(""));
      for (const auto& p : now.phases)
        std::cout << fmt::format("  {:<6} packing_density {:.5f} +- {:.5f}\n", p.phase, p.density.packing_density,
                                 p.density.standard_uncertainty);
    }
    if (!r.changes.empty()) print_stale(r.dependents, id);
  });
}

// ---- delete, history ------------------------------------------------------------------------

void run_delete(const EditArgs& a) {
  if (a.id.empty()) throw InputError("ID", "required: the experiment id (see `rigtwin experiment list`)");
  const auto id = parse_experiment_id(a.id, "ID");
  const std::string reason = require_reason(a);
  with_db_errors(
      [&] {
        auto conn = open_db_for_write(a.db);
        db::DeleteResult r;
        try {
          r = db::delete_experiment(conn, id, a.cascade ? db::DeletePolicy::cascade : db::DeletePolicy::refuse, reason);
        } catch (const InputError& e) {
          throw InputError(e.where() == "experiment" ? "ID" : e.where(), error_message_of(e));
        }
        const auto& d = r.dependents;
        if (a.json) {
          nlohmann::ordered_json j;
          j["experiment_id"] = id;
          j["deleted_twin_predictions"] = d.twin_predictions;
          j["deleted_calibrations"] = d.calibrations;
          j["unlinked_simulations"] = d.simulations;
          j["unlinked_sensor_runs"] = d.sensor_runs;
          j["audit_entries"] = r.record.size();
          print_json(j);
          return;
        }
        std::cout << fmt::format("experiment {} deleted; its values are kept in the audit (`rigtwin experiment history {}`)\n",
                                 id, id);
        if (!d.twin_predictions.empty()) std::cout << "  deleted with it: twin predictions " << id_list(d.twin_predictions) << '\n';
        if (!d.calibrations.empty()) std::cout << "  deleted with it: calibrations " << id_list(d.calibrations) << '\n';
        if (!d.simulations.empty()) std::cout << "  kept, unlinked: simulations " << id_list(d.simulations) << '\n';
        if (!d.sensor_runs.empty()) std::cout << "  kept, unlinked: sensor runs " << id_list(d.sensor_runs) << '\n';
      },
      {{"cascade", "--cascade"}});
}

void run_history(const EditArgs& a) {
  if (a.id.empty()) throw InputError("ID", "required: the experiment id");
  const auto id = parse_experiment_id(a.id, "ID");
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const auto h = db::experiment_history(conn, id);
    if (a.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& e : h) j.push_back(audit_json(e));
      print_json(j);
      return;
    }
    if (h.empty()) {
      std::cout << fmt::format("experiment {}: no edits or deletion recorded\n", id);
      return;
    }
    std::string last;
    for (const auto& e : h) {
      const std::string when = e.changed_at + " " + e.action;
      if (when != last) std::cout << fmt::format("{} {} ({}):\n", e.changed_at, e.action, e.reason);
      last = when;
      std::cout << fmt::format("  {}: {}{}\n", e.field, e.old_value.value_or("(none)"),
                               e.new_value ? " -> " + *e.new_value : std::string());
    }
  });
}

}  // namespace

void add_experiment_edit_subcommands(CLI::App& cmd) {
  auto a = std::make_shared<EditArgs>();

  CLI::App* imp = cmd.add_subcommand("import", "import a lab's sheet (CSV): every row checked first, nothing stored if any is bad");
  imp->add_option("FILE", a->file, "the sheet (columns: `--template`)")->type_name("FILE");
  add_db_option(imp, a->db, "SQLite file (created if missing)");
  imp->add_flag("--dry-run", a->dry_run, "check every row and say what would be added; store nothing");
  imp->add_flag("--template", a->template_sheet, "write an empty sheet with every column described, then stop");
  imp->add_option("--heights-per-phase", a->heights_per_phase, "with --template: bed height readings per phase")
      ->capture_default_str();
  imp->add_option("--rig", a->rig, "with --template: as many height columns as this rig's protocol asks (--db)");
  imp->add_option("--out", a->out, "with --template: the file to write (default: stdout)");
  imp->add_flag("--force", a->force, "with --template --out: replace an existing file");
  imp->add_flag("--json", a->json, "print the rows (or the problems) as JSON");
  imp->callback([a] { run_import(*a); });

  CLI::App* edit = cmd.add_subcommand("edit", "change a stored experiment; Eq. 8 recomputed, the old values audited");
  edit->add_option("ID", a->id, "experiment id");
  add_db_option(edit, a->db, "SQLite file");
  edit->add_option("--reason", a->reason, "why (kept in the audit record)");
  edit->add_option("--rig", a->rig, "rig name or id");
  edit->add_option("--powder", a->powder, "powder name or id");
  edit->add_option("--container", a->container, "container name or id");
  edit->add_option("--mass-g", a->mass_g, "powder mass m_p (g)");
  edit->add_option("--balance-resolution-g", a->balance_resolution_g, "balance resolution (g)");
  edit->add_option("--heights-before-mm", a->heights_before_mm, "bed heights before vibration, comma-separated (mm)");
  edit->add_option("--heights-after-mm", a->heights_after_mm, "bed heights after vibration, comma-separated (mm)");
  for (std::size_t i = 0; i < 3; ++i) {
    edit->add_option(std::string("--inverter-hz-") + cEditAxes[i], a->inverter_hz[i],
                     std::string("inverter frequency of the ") + cEditAxes[i] + " motor (Hz, 0 = off)");
    edit->add_option(std::string("--eccentric-") + cEditAxes[i], a->eccentric[i],
                     std::string("eccentric-block setting of the ") + cEditAxes[i] + " motor");
  }
  edit->add_option("--table", a->table, "carrying table: top|middle|bottom");
  edit->add_option("--duration-s", a->duration_s, "vibration duration (s)");
  edit->add_option("--operator", a->operator_name, "who ran it")->each([a](const std::string&) { a->operator_given = true; });
  edit->add_option("--note", a->note, "free text")->each([a](const std::string&) { a->note_given = true; });
  edit->add_option("--time", a->time, "when it was done (UTC: YYYY-MM-DD[ HH:MM[:SS]] or ISO 8601 with offset)");
  edit->add_flag("--json", a->json, "print the changes as JSON");
  edit->callback([a] { run_edit(*a); });

  CLI::App* del = cmd.add_subcommand("delete", "delete an experiment; its values are kept in the audit record");
  del->add_option("ID", a->id, "experiment id");
  add_db_option(del, a->db, "SQLite file");
  del->add_option("--reason", a->reason, "why (kept in the audit record)");
  del->add_flag("--cascade", a->cascade,
                "also delete the twin predictions and calibrations that use it (default: refuse); its simulations "
                "and sensor runs are kept, unlinked");
  del->add_flag("--json", a->json, "print what was deleted as JSON");
  del->callback([a] { run_delete(*a); });

  CLI::App* hist = cmd.add_subcommand("history", "the audit record of an experiment (edits, deletion), also once deleted");
  hist->add_option("ID", a->id, "experiment id");
  add_db_option(hist, a->db, "SQLite file");
  hist->add_flag("--json", a->json, "print JSON");
  hist->callback([a] { run_history(*a); });
}

}  // namespace rigtwin::app
