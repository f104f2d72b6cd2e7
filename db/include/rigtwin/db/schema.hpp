#pragma once
// The schema of the project's SQLite file and its migrations, keyed on PRAGMA user_version.
// Migration N -> N+1 is one SQL script applied in one transaction, so a crash mid-migration
// leaves the file at version N. A file whose user_version is newer than this build knows is
// refused (never migrated down). docs/schema.md describes every table and column.
#include <string>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {

/// The version this build writes: 1 experiments store, 2 sensor runs, 3 simulations,
/// 4 sensor-run recorder (pid, host, last commit), 5 twin runs (content hash, kind, motion,
/// settled beds).
[[nodiscard]] int latest_schema_version() noexcept;
/// PRAGMA user_version of `db` (0 for an empty file).
[[nodiscard]] int schema_version(Connection& db);

/// Brings `db` to `target_version` (default: latest), one transaction per step. Throws
/// rigtwin::InputError(file, "...") if the file's version is newer than this build knows, or if
/// it needs migrating but was opened read-only.
void migrate(Connection& db, int target_version = -1);

/// Opens `file` and migrates it to the latest version (read_only: only checks the version).
[[nodiscard]] Connection open_database(const std::string& file,
                                       OpenMode mode = OpenMode::read_write_create,
                                       int busy_timeout_ms = 5000);

/// Current UTC time as ISO-8601 with milliseconds, e.g. "2026-12-14T05:08:14.123Z".
[[nodiscard]] std::string utc_now_iso8601();

}  // namespace rigtwin::db
