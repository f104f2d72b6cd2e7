// See db_cli.hpp.
#include "db_cli.hpp"

#include <sqlite3.h>

#include <CLI/CLI.hpp>
#include <cstdlib>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

namespace {

/// The schema checks name the file; on the command line they belong to --db.
db::Connection open_as_flag(const std::string& file, db::OpenMode mode, int busy_timeout_ms = 5000) {
  try {
    return db::open_database(file, mode, busy_timeout_ms);
  } catch (const InputError& e) {
    if (e.where() == file) throw InputError("--db", e.what());
    throw;
  }
}

}  // namespace

CLI::Option* add_db_option(CLI::App* cmd, std::string& file, const std::string& help) {
  // A lab that works in one database sets RIGTWIN_DB once; a --db given still wins. The default is
  // read here rather than by CLI11's envname: several subcommands share one argument struct, and
  // CLI11 would write the variable into every one of their options, over a --db already parsed.
  if (const char* env = std::getenv(cDbEnvVar); env != nullptr && *env != '\0') file = env;
  return cmd->add_option("--db", file, help + " (default: $" + cDbEnvVar + ", else " + cDefaultDbFile + ")")
      ->type_name("FILE")
      ->capture_default_str();
}

db::Connection open_db_for_write(const std::string& file, int busy_timeout_ms) {
  return open_as_flag(file, db::OpenMode::read_write_create, busy_timeout_ms);
}

db::Connection open_db_for_read(const std::string& file) {
  try {
    return open_as_flag(file, db::OpenMode::read_write);
  } catch (const db::Error& e) {
    if (e.primary_code() != SQLITE_READONLY) throw;
    return open_as_flag(file, db::OpenMode::read_only);
  }
}

void with_db_errors(const std::function<void()>& body, const FlagNames& flags) {
  try {
    body();
  } catch (const InputError& e) {
    for (const auto& [where, flag] : flags) {
      if (e.where() != where) continue;
      const std::string what = e.what();
      const std::string prefix = where + ": ";
      throw InputError(flag, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
    }
    throw;
  } catch (const db::Error& e) {
    switch (e.primary_code()) {
      case SQLITE_CANTOPEN:
      case SQLITE_READONLY:
      case SQLITE_BUSY:
      case SQLITE_LOCKED:
      case SQLITE_NOTADB:
      case SQLITE_CORRUPT:
      case SQLITE_PERM:
        throw InputError("--db", e.what());
      default: throw;
    }
  }
}

}  // namespace rigtwin::app
