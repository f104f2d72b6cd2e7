// Value types and examples in --help (see cli_help.hpp).
#include "cli_help.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <vector>
#include <string_view>

namespace rigtwin::app {

namespace {

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

/// The type a TEXT flag carries, from its name (units in flag names are the project's rule) and
/// its description; "" where it is text indeed (names, notes, URIs).
std::string value_type(const std::string& name, const std::string& description) {
  if (name == "--dir" || name == "--examples") return "DIR";
  if (name == "--log" || name == "--log-out" || name == "--out" || name == "--scene") return "FILE";
  if (name == "--samples") return "HZ:HZ,...";
  if (name == "--dt-s") return "SECONDS|auto";
  if (name == "--serve") return "[ADDR:]PORT";
  if (name == "--points") return "SETTING:MM,...";
  if (name == "--date" || name == "--calibrated-on") return "YYYY-MM-DD";
  if (name == "--tables" || name == "--heights-per-phase") return "INT";
  if (name == "--gain") return "NUMBER";
  static constexpr std::array<std::string_view, 11> cIntegers = {
      "--experiment", "--run", "--simulation", "--replicas", "--jobs", "--threads", "--seed", "--particles",
      "--count", "--id", "--required-heights"};
  for (const auto i : cIntegers)
    if (name == i) return "INT";
  const bool list = description.find("comma") != std::string::npos;
  static constexpr std::array<std::string_view, 6> cLists = {"--channels", "--experiments", "--sizes-um",
                                                             "--cumulative-percent", "--table-um", "--table-percent"};
  for (const auto l : cLists)
    if (name == l) return "LIST";
  // A unit among the name's words (--heights-before-mm, --inverter-hz-x, --particle-density-kg-m3).
  static constexpr std::array<std::string_view, 15> cUnits = {"mm", "hz", "s", "g", "um", "m3", "pa", "mb",
                                                              "rpm", "percent", "cycles", "sigmas", "std", "slip",
                                                              "kg"};
  std::string_view rest = std::string_view(name).substr(2);
  while (!rest.empty()) {
    const auto dash = rest.find('-');
    const std::string_view word = rest.substr(0, dash);
    for (const auto u : cUnits)
      if (word == u) return list ? "LIST" : "NUMBER";
    if (dash == std::string_view::npos) break;
    rest.remove_prefix(dash + 1);
  }
  if (name == "--tolerance" || name == "--settle-tolerance" || name == "--initial-density" ||
      ends_with(name, "-density") || name.rfind("--eccentric-", 0) == 0)
    return "NUMBER";
  return "";
}

/// Flags whose command checks them itself, with a message that says where to find a value
/// (`rigtwin powder list`), so they are not CLI11-required; --help still says REQUIRED.
bool checked_required(const std::string& path, const std::string& name) {
  static const std::map<std::string, std::vector<std::string>> cRequired = {
      {"container add", {"--name", "--diameter-mm", "--height-mm"}},
      {"density", {"--mass-g", "--diameter-mm", "--heights-mm"}},
      {"experiment add", {"--powder", "--container", "--mass-g", "--heights-before-mm"}},
      {"experiment edit", {"--reason"}},
      {"experiment delete", {"--reason"}},
      {"calibrate", {"--params", "--budget"}},
      {"motor", {"--frequency-hz"}},
      {"powder add", {"--name", "--material"}},
      {"rig add", {"--name"}},
      {"rig set-motor", {"--rig", "--axis", "--rated-speed-rpm", "--rated-frequency-hz"}},
      {"rig calibrate-eccentric", {"--rig", "--axis", "--points"}},
      {"sensor add", {"--rig", "--channel", "--model", "--serial", "--gain", "--offset-mm", "--unit", "--calibrated-on"}}};
  const auto it = cRequired.find(path);
  return it != cRequired.end() && std::find(it->second.begin(), it->second.end(), name) != it->second.end();
}

void finish(CLI::App* cmd, const std::string& path) {
  for (const CLI::Option* o : cmd->get_options()) {
    if (o->get_lnames().empty()) continue;  // positionals name their own type
    const std::string name = "--" + o->get_lnames().front();
    CLI::Option* opt = cmd->get_option_no_throw(name);
    if (opt == nullptr) continue;
    const std::string type = opt->get_type_name();
    if (type != "TEXT" && type.rfind("TEXT ", 0) != 0) continue;  // typed already (INT, FLOAT, FILE, a set)
    std::string t = value_type(name, opt->get_description());
    if (t.empty()) t = "TEXT";
    if (checked_required(path, name)) t += " REQUIRED";
    opt->type_name(t + type.substr(4));  // keeps a "TEXT ..." suffix (e.g. " ...")
  }
  const auto& examples = command_examples();
  if (const auto it = examples.find(path); it != examples.end()) cmd->footer("\nExample:\n  " + it->second);
  for (CLI::App* sub : cmd->get_subcommands({})) finish(sub, path.empty() ? sub->get_name() : path + " " + sub->get_name());
}

}  // namespace

const std::map<std::string, std::string>& command_examples() {
  static const std::map<std::string, std::string> cExamples = {
      {"", "rigtwin demo                 # the main job on its embedded defaults"},
      {"motor", "rigtwin motor --rated-speed-rpm 2880 --rated-frequency-hz 50 --frequency-hz 30 --amplitude-mm 0.3"},
      {"motor fit", "rigtwin motor fit --rated-speed-rpm 2880 --rated-frequency-hz 50 --samples 30:28.5,40:38.1"},
      {"density",
       "rigtwin density --mass-g 120.5 --material 316L --diameter-mm 30 --heights-mm "
       "21.2,21.4,21.1,21.3,21.2,21.5,21.3,21.2,21.4,21.3"},
      {"psd", "rigtwin psd stats --distribution gaussian --mean-um 30 --std-um 6"},
      {"psd sample", "rigtwin psd sample --distribution gaussian --mean-um 30 --std-um 6 --count 1000 --seed 1"},
      {"psd stats", "rigtwin psd stats --distribution lognormal --mean-um 30 --geometric-std 1.3"},
      {"experiment", "rigtwin experiment list --db lab.db"},
      {"experiment add",
       "rigtwin experiment add --db lab.db --powder iron30 --container jar30 --mass-g 120.5 --heights-before-mm "
       "52,52,52,52,52,52,52,52,52,52 --heights-after-mm 46,46,46,46,46,46,46,46,46,46 --inverter-hz-x 30 "
       "--eccentric-x 40 --duration-s 30"},
      {"experiment list", "rigtwin experiment list --db lab.db --json"},
      {"experiment show", "rigtwin experiment show 3 --db lab.db --json"},
      {"experiment export", "rigtwin experiment export --db lab.db --id 3 --out experiment-3.csv"},
      {"experiment import", "rigtwin experiment import --db lab.db sheet.csv --dry-run"},
      {"experiment edit", "rigtwin experiment edit 3 --db lab.db --mass-g 120.7 --reason \"balance re-read\""},
      {"experiment delete", "rigtwin experiment delete 3 --db lab.db --reason \"wrong container\" --cascade"},
      {"experiment history", "rigtwin experiment history 3 --db lab.db"},
      {"powder", "rigtwin powder list --db lab.db"},
      {"powder add", "rigtwin powder add --db lab.db --name iron30 --material iron --psd gaussian --mean-um 30 --std-um 6"},
      {"powder list", "rigtwin powder list --db lab.db --json"},
      {"container", "rigtwin container list --db lab.db"},
      {"container add", "rigtwin container add --db lab.db --name jar30 --diameter-mm 30 --height-mm 60"},
      {"container list", "rigtwin container list --db lab.db --json"},
      {"daq", "rigtwin daq record --source 'virtual:?table=top&fx=30&ax_mm=0.5' --db lab.db --duration-s 2"},
      {"daq record", "rigtwin daq record --source serial:/dev/ttyUSB0?baud=115200 --db lab.db --experiment 3 --duration-s 30 "
                     "--serve 8080"},
      {"monitor", "rigtwin monitor --db lab.db --serve 0.0.0.0:8080 --token"},
      {"daq runs", "rigtwin daq runs --db lab.db --json"},
      {"daq simulate", "rigtwin daq simulate --source 'virtual:?table=top&fx=30&ax_mm=0.5' --out virtual.csv"},
      {"daq analyze", "rigtwin daq analyze --log examples/logs/virtual-30hz.csv --json"},
      {"daq export", "rigtwin daq export --db lab.db --run 4 --out run-4.csv"},
      {"sim", "rigtwin sim run examples/scenes/hertz_collision.toml --json"},
      {"sim run", "rigtwin sim run examples/scenes/s2_vibrate.toml --out s2 --threads 2"},
      {"sim check", "rigtwin sim check examples/scenes/s2_vibrate.toml"},
      {"twin", "rigtwin twin run --db lab.db --experiment 3 --json"},
      {"twin run", "rigtwin twin run --db lab.db --experiment 3 --replicas 3 --json"},
      {"twin list", "rigtwin twin list --db lab.db --experiment 3"},
      {"sweep",
       "rigtwin sweep --db lab.db --powder iron30 --container jar30 --amplitudes-mm 0.3,0.5 --frequencies-hz "
       "5,10,15,20,25,30,35 --jobs 2"},
      {"calibrate",
       "rigtwin calibrate --db lab.db --experiments 3,5,11 --params friction,rolling_friction --budget 36 --jobs 2 "
       "--json"},
      {"calibrate list", "rigtwin calibrate list --db lab.db --json"},
      {"calibrate show", "rigtwin calibrate show 1 --db lab.db --json"},
      {"calibrate activate", "rigtwin calibrate activate 1 --db lab.db"},
      {"optimize",
       "rigtwin optimize --db lab.db --powder iron30 --container jar30 --amplitudes-mm 0.1:0.5 --frequencies-hz 5:35 "
       "--budget 17 --jobs 2 --json"},
      {"report", "rigtwin report --db lab.db --out report.html"},
      {"export", "rigtwin export series --db lab.db --simulation 12 --out series-12.csv"},
      {"export experiments", "rigtwin export experiments --db lab.db --out experiments.csv"},
      {"export simulations", "rigtwin export simulations --db lab.db --out simulations.csv"},
      {"export series", "rigtwin export series --db lab.db --simulation 12 --out series-12.csv"},
      {"export scene", "rigtwin export scene --db lab.db --simulation 12 --out scene-12.toml"},
      {"export table", "rigtwin export table settled_beds --db lab.db"},
      {"export vtk", "rigtwin export vtk --db lab.db --simulation 12 --out vtk-12"},
      {"export hdf5", "rigtwin export hdf5 --db lab.db --out lab.h5 --runs 3,4"},
      {"demo", "rigtwin demo --dir rigtwin-demo --jobs 2"},
      {"rig", "rigtwin rig show lab-rig --db lab.db"},
      {"rig add", "rigtwin rig add --db lab.db --name lab-rig --tables 3 --heights-per-phase 10"},
      {"rig list", "rigtwin rig list --db lab.db --json"},
      {"rig show", "rigtwin rig show lab-rig --db lab.db --json"},
      {"rig set-motor",
       "rigtwin rig set-motor --db lab.db --rig lab-rig --axis x --rated-speed-rpm 2880 --rated-frequency-hz 50"},
      {"rig calibrate-eccentric",
       "rigtwin rig calibrate-eccentric --db lab.db --rig lab-rig --axis x --points 0:0,50:0.25,100:0.5 "
       "--reference-load-kg 2 --date 2026-11-30"},
      {"sensor", "rigtwin sensor list --db lab.db --rig lab-rig"},
      {"sensor add",
       "rigtwin sensor add --db lab.db --rig lab-rig --channel top.x --model LK-G5001 --serial 1234 --gain 1.002 "
       "--offset-mm -0.013 --unit mm --calibrated-on 2026-11-30"},
      {"sensor list", "rigtwin sensor list --db lab.db --rig lab-rig --json"},
  };
  return cExamples;
}

void finish_help(CLI::App& root) { finish(&root, ""); }

}  // namespace rigtwin::app
