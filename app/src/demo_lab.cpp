// The demo's lab (see demo_lab.hpp).
#include "demo_lab.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "cli_util.hpp"
#include "rigtwin/db/experiments.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app::demo {

namespace fs = std::filesystem;

namespace {
std::string demo_note(const std::string& label) { return "demo:" + label; }
}  // namespace

fs::path find_examples(const std::string& given) {
  std::vector<fs::path> candidates;
  if (!given.empty()) {
    // Asked for by name: that folder or an error naming it, never another one silently.
    if (fs::exists(fs::path(given) / cReadings)) return given;
    throw InputError("--examples", fmt::format("{} holds no {}", given, cReadings));
  }
  candidates.emplace_back("examples");
  // Beside the command: bin/../share/rigtwin/examples of an installed or copied tree, before the
  // source tree it was built from (which another machine does not have).
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((self.parent_path() / RIGTWIN_BIN_TO_DATA / "examples").lexically_normal());
  candidates.emplace_back(fs::path(RIGTWIN_SOURCE_DIR) / "examples");
  std::string tried;
  for (const auto& c : candidates) {
    if (fs::exists(c / cReadings, ec)) return c;
    tried += (tried.empty() ? "" : ", ") + c.string();
  }
  throw InputError("--examples", fmt::format("cannot find {} under {}; pass --examples DIR", cReadings, tried));
}


std::vector<Reading> load_readings(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot open the demo readings");
  std::vector<Reading> rows;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) { header_seen = true; continue; }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    const std::string where = fmt::format("{}:{}", file.string(), line_no);
    if (f.size() != 25) throw InputError(where, fmt::format("expected 25 fields, got {}", f.size()));
    Reading r;
    r.label = f[0];
    r.setting = parse_number(f[1], where + " eccentric_setting");
    r.inverter_hz = parse_number(f[2], where + " inverter_hz");
    r.duration_s = parse_number(f[3], where + " duration_s");
    r.mass_g = parse_number(f[4], where + " mass_g");
    for (int i = 0; i < 10; ++i) r.before_mm.push_back(parse_number(f[5 + i], where + " before"));
    for (int i = 0; i < 10; ++i) r.after_mm.push_back(parse_number(f[15 + i], where + " after"));
    rows.push_back(std::move(r));
  }
  return rows;
}

// Step 2-3: rig, powder, container, experiments. Returns label -> experiment id.
std::map<std::string, std::int64_t> enter_experiments(db::Connection& conn, const std::vector<Reading>& readings,
                                                      int& added) {
  db::ensure_default_rig(conn);
  if (!db::find_rig(conn, cRig)) {
    // The paper's rig with the demo's eccentric calibration (setting -> amplitude, an
    // assumption stated in demo_amplitude_m), so the report can group experiments by amplitude.
    db::Rig rig = *db::find_rig(conn, "yang2020");
    rig.name = cRig;
    rig.note = "the paper's rig with an ASSUMED demo eccentric calibration (A = 7.5 um per setting unit on x and z)";
    rig.calibration.clear();
    for (const double setting : {40.0, 70.0}) {
      for (const char axis : {'x', 'y', 'z'})
        rig.calibration.push_back({axis, setting, axis == 'y' ? 0.0 : amplitude_m(setting), 0.1});
    }
    db::add_rig(conn, rig);
  }
  if (!db::find_powder(conn, cPowder)) {
    db::Powder p;
    p.name = cPowder;
    p.material_key = "iron";
    p.particle_density_kg_m3 = 7870.0;
    p.psd_kind = db::PsdKind::gaussian;
    p.psd_mean_m = 30e-6;  // the paper's iron powder, d50 = 30 um (Section 2.2)
    p.psd_std_m = 6e-6;    // "variance 0.2" read as sigma = 0.2 * mean (Section 4.1)
    p.note = "demo powder: iron, Gaussian d = 30 +- 6 um";
    db::add_powder(conn, p);
  }
  if (!db::find_container(conn, cContainer)) {
    db::Container c;
    c.name = cContainer;
    c.inner_diameter_m = 30e-3;
    c.height_m = 300e-3;  // the paper's 300 mm organic-glass container (Section 2.2)
    c.diameter_tolerance_m = 0.05e-3;
    c.note = "demo container: 30 mm inner diameter (assumed; the paper gives only the height)";
    db::add_container(conn, c);
  }
  std::map<std::string, std::int64_t> ids;
  for (const auto& e : db::list_experiments(conn)) {
    if (e.note.rfind("demo:", 0) == 0) ids[e.note.substr(5)] = e.id;
  }
  for (const auto& r : readings) {
    if (ids.count(r.label) != 0) continue;
    db::ExperimentInput in;
    in.rig = cRig;
    in.powder = cPowder;
    in.container = cContainer;
    in.powder_mass_kg = r.mass_g * 1e-3;
    in.balance_resolution_kg = 1e-5;
    // 2-D vibration, horizontal x and vertical z at the same inverter frequency (Section 2.3).
    in.inverter_frequency_hz = {r.inverter_hz, 0.0, r.inverter_hz};
    in.eccentric_setting = {r.setting, 0.0, r.setting};
    in.vibration_duration_s = r.duration_s;
    in.operator_name = "rigtwin demo";
    in.note = demo_note(r.label);
    for (double h : r.before_mm) in.heights_before_m.push_back(h * 1e-3);
    for (double h : r.after_mm) in.heights_after_m.push_back(h * 1e-3);
    ids[r.label] = db::add_experiment(conn, in);
    ++added;
  }
  return ids;
}


}  // namespace rigtwin::app::demo
