// `rigtwin report`: one self-contained HTML page (inline SVG, no network) with experiments and
// twin side by side (issue 5 "Report"): density vs frequency per amplitude with Eq. 8 error bars
// and simulations as lines (Fig. 7/8), density vs Gamma (Fig. 9, Eq. 17), displacement traces
// with the fitted sine, the PSD against its model, a table per experiment and the best (A, f).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "rigtwin/report/html.hpp"
#include "rigtwin/report/page_file.hpp"
#include "rigtwin/report/query.hpp"
#include "version.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {
namespace {

struct ReportArgs {
  std::string db = cDefaultDbFile, experiments, series, out = "report.html";
  bool json = false;
};

}  // namespace

namespace {

void run_report(const ReportArgs& a) {
  report::ReportSelection sel;
  if (!a.experiments.empty() && !a.series.empty()) throw InputError("--series", "give --experiments or --series, not both");
  const std::vector<double> ids = a.experiments.empty() ? std::vector<double>{}
                                                        : parse_number_list(a.experiments, "--experiments");
  for (const double id : ids) {
    if (id < 1 || id != static_cast<double>(static_cast<std::int64_t>(id)))
      throw InputError("--experiments", fmt::format("expected experiment ids, got {}", id));
    sel.experiment_ids.push_back(static_cast<std::int64_t>(id));
  }
  sel.series_name = a.series;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    const report::ReportData data = report::load_report_data(conn, {a.db, code_version()}, sel);
    report::write_report_file(data, a.out);
  }, {{"experiments", "--experiments"}, {"series", "--series"}, {a.out, "--out"}});
  const auto bytes = std::filesystem::file_size(a.out);
  if (a.json) {
    print_json({{"out", a.out}, {"bytes", bytes}, {"db", a.db}});
  } else {
    std::cout << fmt::format("wrote {} ({} kB)\n", a.out, bytes / 1024);
  }
}

}  // namespace

void add_report_command(CLI::App& root) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = root.add_subcommand("report", "self-contained HTML report: experiments and twin side by side "
                                            "(the paper's Fig. 7-9, traces, PSD, tables)");
  add_db_option(cmd, a->db, "project SQLite file");
  cmd->add_option("--experiments", a->experiments, "only these experiment ids, comma-separated");
  cmd->add_option("--series", a->series, "a sweep's name: its runs as the lines, with its bed's experiments");
  cmd->add_option("--out", a->out, "HTML file to write")->capture_default_str();
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([a] { run_report(*a); });
}

}  // namespace rigtwin::app
