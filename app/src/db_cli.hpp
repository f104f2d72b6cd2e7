#pragma once
// Opening the project's SQLite file from a subcommand (`--db FILE`, default rigtwin.db in the
// current folder): failures a user can fix (missing, read-only, locked, not a database, newer
// schema) become rigtwin::InputError("--db", ...) so main() prints one line and exits 2.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rigtwin/db/sqlite.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace rigtwin::app {

inline constexpr const char* cDefaultDbFile = "rigtwin.db";
/// The environment variable that replaces cDefaultDbFile as every command's --db default.
inline constexpr const char* cDbEnvVar = "RIGTWIN_DB";

/// Creates the file if missing and migrates it (add, record).
/// `busy_timeout_ms`: how long to wait for another process's write lock before giving up.
/// `--db FILE` on `cmd`: the project's SQLite file, default $RIGTWIN_DB, else cDefaultDbFile.
CLI::Option* add_db_option(CLI::App* cmd, std::string& file, const std::string& help);

[[nodiscard]] db::Connection open_db_for_write(const std::string& file, int busy_timeout_ms = 5000);
/// The file must exist; opened writable when possible (so an old schema is migrated), else
/// read-only (list, show, export on a write-protected file).
[[nodiscard]] db::Connection open_db_for_read(const std::string& file);
/// A library's name for what an error is about (its InputError::where(): "experiment", a file
/// path ...) and the flag that gave it on this command ("--experiment", "--out").
using FlagNames = std::vector<std::pair<std::string, std::string>>;

/// Runs `body`, turning user-fixable db::Error into InputError("--db", what), and an InputError
/// whose where() is listed in `flags` into the same message under the flag's name.
void with_db_errors(const std::function<void()>& body, const FlagNames& flags = {});

}  // namespace rigtwin::app
