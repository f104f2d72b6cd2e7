// `rigtwin daq export`: a stored sensor run written back as a log in the documented format
// (docs/daq-format.md), so `daq record --source replay:FILE` of it stores the same run bit for bit
// (issue 18). The writing is record::write_run_log; this file holds the flags and the output file.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>

#include "cli_util.hpp"
#include "commands.hpp"
#include "db_cli.hpp"
#include "output_file.hpp"
#include "rigtwin/db/sensor_runs.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/number_text.hpp"
#include "rigtwin/record/run_log.hpp"

namespace rigtwin::app {
namespace {

struct DaqExportArgs {
  std::string db = cDefaultDbFile, run, out;
  bool force = false, json = false;
};

void run_daq_export(const DaqExportArgs& a) {
  const auto id = model::parse_integer(a.run);
  if (!id || *id < 1) throw InputError("--run", fmt::format("expected a sensor run id (a positive integer), got '{}'", a.run));
  OutputFile file(a.out, a.force);  // refuses an existing --out before any work
  db::SensorRunData run;
  std::vector<db::QuarantinedLine> quarantined;
  with_db_errors([&] {
    auto conn = open_db_for_read(a.db);
    run = db::load_sensor_run(conn, *id);
    quarantined = db::load_quarantined_lines(conn, *id);
  });
  if (run.status != db::RunStatus::complete) {
    // Exported as far as it is committed, not refused: an aborted run is often the one worth replaying.
    spdlog::warn("sensor run {} is {}: exporting the {} samples committed so far", run.run_id, db::to_string(run.status),
                 run.ticks.size());
  }
  record::RunLogResult r;
  {
    std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("--out", fmt::format("cannot write '{}'", a.out));
    r = record::write_run_log(f, run, quarantined);
    f.flush();
    if (!f) throw InputError("--out", fmt::format("writing '{}' failed", a.out));
  }
  file.commit();
  for (const auto& w : r.warnings) spdlog::warn("sensor run {}: {}", run.run_id, w);
  if (a.json) {
    print_json({{"run_id", run.run_id}, {"status", std::string(db::to_string(run.status))}, {"out", a.out},
                {"samples", r.rows}, {"channels", run.info.channels}, {"tick_resolution_s", run.info.tick_resolution_s},
                {"bad_lines_raw", r.quarantined_raw}, {"bad_lines_as_comments", r.quarantined_comments},
                {"warnings", r.warnings}});
  } else {
    std::cout << fmt::format("run {} ({}): {} samples x {} channels, {} bad lines ({} as comments) to {}\n", run.run_id,
                             db::to_string(run.status), r.rows, run.info.channels.size(),
                             r.quarantined_raw + r.quarantined_comments, r.quarantined_comments, a.out);
  }
}

}  // namespace

void add_daq_export_subcommand(CLI::App& daq) {
  auto a = std::make_shared<DaqExportArgs>();
  auto* cmd = daq.add_subcommand("export", "write a stored sensor run back as a CSV log (replay: of it records the "
                                           "same run bit for bit)");
  add_db_option(cmd, a->db, "project SQLite file");
  cmd->add_option("--run", a->run, "sensor run id in --db (see `rigtwin daq runs`)")->required();
  cmd->add_option("--out", a->out, "CSV log to write (docs/daq-format.md)")->required();
  cmd->add_flag("--force", a->force, "overwrite --out if it exists");
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->callback([a] { run_daq_export(*a); });
}

}  // namespace rigtwin::app
