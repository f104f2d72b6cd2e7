// RAII wrappers over the SQLite C API (see sqlite.hpp).
#include "rigtwin/db/sqlite.hpp"

#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace rigtwin::db {

namespace {

/// The OS error behind an I/O failure ("File too large", "No space left on device"), if any.
std::string system_error_of(sqlite3* db, int rc) {
  const int primary = rc & 0xff;
  if (!db || (primary != SQLITE_IOERR && primary != SQLITE_FULL && primary != SQLITE_CANTOPEN)) return {};
  const int err = sqlite3_system_errno(db);
  return err != 0 ? std::string("; OS: ") + std::strerror(err) : std::string();
}

/// The file system holding `file` is mounted read-only (statvfs; false when unknown).
bool on_read_only_fs(const std::string& file) {
  struct statvfs vfs {};
  return !file.empty() && ::statvfs(file.c_str(), &vfs) == 0 && (vfs.f_flag & ST_RDONLY) != 0;
}

std::string describe(int rc, const std::string& file, std::string_view detail) {
  // Friendlier words for the failures a user can fix; the SQLite text follows in brackets.
  std::string what;
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      what = "database is locked by another connection or process (it held the write lock longer than "
             "the busy timeout; retry when it is done)";
      break;
    case SQLITE_IOERR:
      what = on_read_only_fs(file) ? "disk I/O error: its file system is read-only (remounted after a disk error?)"
                                   : "disk I/O error (disk full, file size limit, a file system turned read-only or "
                                     "a failing device)";
      break;
    case SQLITE_READONLY: what = "database is read-only"; break;
    case SQLITE_CANTOPEN: what = "cannot open the database file"; break;
    case SQLITE_NOTADB: what = "file is not an SQLite database"; break;
    case SQLITE_CORRUPT: what = "database file is corrupt"; break;
    case SQLITE_FULL: what = "disk full"; break;
    case SQLITE_CONSTRAINT: what = "constraint failed"; break;
    default: what = "SQLite error"; break;
  }
  std::string msg = file + ": " + what;
  if (!detail.empty()) msg += " (" + std::string(detail) + ")";
  return msg;
}

bool is_memory(const std::string& file) { return file.empty() || file == ":memory:" || file.starts_with("file::memory:"); }

}  // namespace

Error::Error(int code, std::string file, const std::string& message)
    : std::runtime_error(message), mCode(code), mFile(std::move(file)) {}

// ---------------------------------------------------------------------------------------------
Connection::Connection(const std::string& file, OpenMode mode, int busy_timeout_ms)
    : mFile(file), mMode(mode) {
  if (!is_memory(file)) {
    struct stat st {};
    const bool exists = ::stat(file.c_str(), &st) == 0;
    if (!exists && mode != OpenMode::read_write_create)
      throw Error(SQLITE_CANTOPEN, file, file + ": database file does not exist");
    if (exists && S_ISDIR(st.st_mode))
      throw Error(SQLITE_CANTOPEN, file, file + ": is a directory, not a database file");
    // Honour the file's write-permission bits even when running as root (root's open() would
    // succeed and silently write to a file the user marked read-only).
    if (exists && mode != OpenMode::read_only) {
      if ((::access(file.c_str(), W_OK) != 0 && errno == EROFS) || on_read_only_fs(file))
        throw Error(SQLITE_READONLY, file, file + ": database file is on a read-only file system");
      if ((st.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 || ::access(file.c_str(), W_OK) != 0)
        throw Error(SQLITE_READONLY, file, file + ": database file is read-only (no write permission)");
    }
  }
  int flags = SQLITE_OPEN_NOMUTEX;  // one connection per thread
  switch (mode) {
    case OpenMode::read_write_create: flags |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE; break;
    case OpenMode::read_write: flags |= SQLITE_OPEN_READWRITE; break;
    case OpenMode::read_only: flags |= SQLITE_OPEN_READONLY; break;
  }
  const int rc = sqlite3_open_v2(file.empty() ? ":memory:" : file.c_str(), &mDb, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string detail = mDb ? sqlite3_errmsg(mDb) : sqlite3_errstr(rc);
    sqlite3_close(mDb);
    mDb = nullptr;
    throw Error(rc, file, describe(rc, file, detail));
  }
  if (mode != OpenMode::read_only && !is_memory(file) && sqlite3_db_readonly(mDb, "main") == 1) {
    // SQLite falls back to read-only when the OS refuses to open the file for writing (a file
    // system that turned read-only without saying so to statvfs, such as ext4 after an error).
    sqlite3_close(mDb);
    mDb = nullptr;
    throw Error(SQLITE_READONLY, file, file + ": database file is read-only (the OS refused to open it for writing: "
                                              "a read-only file system?)");
  }
  sqlite3_extended_result_codes(mDb, 1);
  sqlite3_busy_timeout(mDb, busy_timeout_ms);
  try {
    // Reading the schema here turns "not a database" into an error at open, not later.
    exec("PRAGMA foreign_keys = ON;");
    prepare("SELECT count(*) FROM sqlite_master").step();
    if (mode != OpenMode::read_only && !is_memory(file)) {
      // WAL: readers never block the recorder, and a killed writer leaves only an uncommitted
      // tail in the -wal file. synchronous=NORMAL is durable against process kills (the
      // committed frames are in the OS) and only risks the last commits on power loss or a
      // file system that fails; the sensor recorder raises it to FULL (sensor_runs.cpp).
      exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;");
    }
  } catch (...) {
    sqlite3_close(mDb);
    mDb = nullptr;
    throw;
  }
}

Connection::~Connection() {
  if (mDb) sqlite3_close_v2(mDb);
}

Connection::Connection(Connection&& other) noexcept
    : mDb(std::exchange(other.mDb, nullptr)), mFile(std::move(other.mFile)), mMode(other.mMode) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    if (mDb) sqlite3_close_v2(mDb);
    mDb = std::exchange(other.mDb, nullptr);
    mFile = std::move(other.mFile);
    mMode = other.mMode;
  }
  return *this;
}

void Connection::fail(int rc, std::string_view context) const {
  std::string detail = mDb ? sqlite3_errmsg(mDb) : sqlite3_errstr(rc);
  detail += system_error_of(mDb, rc);
  if (!context.empty()) detail += std::string("; in: ") + std::string(context.substr(0, 120));
  throw Error(rc, mFile, describe(rc, mFile, detail));
}

void Connection::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(mDb, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string detail = err ? err : sqlite3_errstr(rc);
    detail += system_error_of(mDb, rc);
    sqlite3_free(err);
    throw Error(sqlite3_extended_errcode(mDb), mFile,
                describe(rc, mFile, detail + "; in: " + text.substr(0, 120)));
  }
}

Statement Connection::prepare(std::string_view sql) { return Statement(*this, sql); }

std::int64_t Connection::last_insert_rowid() const noexcept { return sqlite3_last_insert_rowid(mDb); }
int Connection::changes() const noexcept { return sqlite3_changes(mDb); }

// ---------------------------------------------------------------------------------------------
Statement::Statement(Connection& db, std::string_view sql) : mDb(&db) {
  const int rc = sqlite3_prepare_v3(db.handle(), sql.data(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &mStmt, nullptr);
  if (rc != SQLITE_OK) db.fail(rc, sql);
}

Statement::~Statement() {
  if (mStmt) sqlite3_finalize(mStmt);
}

Statement::Statement(Statement&& other) noexcept
    : mDb(other.mDb), mStmt(std::exchange(other.mStmt, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (mStmt) sqlite3_finalize(mStmt);
    mDb = other.mDb;
    mStmt = std::exchange(other.mStmt, nullptr);
  }
  return *this;
}

void Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK) mDb->fail(rc, "bind parameter " + std::to_string(index));
}

Statement& Statement::bind(int index, double value) {
  check_bind(sqlite3_bind_double(mStmt, index, value), index);
  return *this;
}
Statement& Statement::bind(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(mStmt, index, static_cast<sqlite3_int64>(value)), index);
  return *this;
}
Statement& Statement::bind(int index, std::string_view text) {
  check_bind(sqlite3_bind_text64(mStmt, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
             index);
  return *this;
}
Statement& Statement::bind_blob(int index, std::span<const unsigned char> bytes) {
  // A zero-length blob is stored as an empty BLOB, not NULL.
  static const unsigned char empty = 0;
  check_bind(sqlite3_bind_blob64(mStmt, index, bytes.empty() ? &empty : bytes.data(), bytes.size(),
                                 SQLITE_TRANSIENT),
             index);
  return *this;
}
Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(mStmt, index), index);
  return *this;
}

int Statement::parameter_index(const char* name) const {
  const int index = sqlite3_bind_parameter_index(mStmt, name);
  if (index == 0) throw Error(SQLITE_RANGE, mDb->file(), mDb->file() + ": no SQL parameter named " + name);
  return index;
}

bool Statement::step() {
  const int rc = sqlite3_step(mStmt);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const char* sql = sqlite3_sql(mStmt);
  sqlite3_reset(mStmt);
  mDb->fail(rc, sql ? sql : "");
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() { sqlite3_reset(mStmt); }
void Statement::clear_bindings() { sqlite3_clear_bindings(mStmt); }

int Statement::column_count() const noexcept { return sqlite3_column_count(mStmt); }
bool Statement::is_null(int column) const noexcept { return sqlite3_column_type(mStmt, column) == SQLITE_NULL; }
std::int64_t Statement::column_int64(int column) const noexcept { return sqlite3_column_int64(mStmt, column); }
double Statement::column_double(int column) const noexcept { return sqlite3_column_double(mStmt, column); }
std::string Statement::column_text(int column) const {
  const auto* p = sqlite3_column_text(mStmt, column);
  const int n = sqlite3_column_bytes(mStmt, column);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n)) : std::string();
}
std::span<const unsigned char> Statement::column_blob(int column) const noexcept {
  const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(mStmt, column));
  const int n = sqlite3_column_bytes(mStmt, column);
  return p ? std::span<const unsigned char>(p, static_cast<std::size_t>(n)) : std::span<const unsigned char>();
}
std::optional<std::int64_t> Statement::column_optional_int64(int column) const noexcept {
  if (is_null(column)) return std::nullopt;
  return column_int64(column);
}
std::optional<double> Statement::column_optional_double(int column) const noexcept {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}

// ---------------------------------------------------------------------------------------------
Transaction::Transaction(Connection& db) : mDb(db) {
  // Nested use (an add_* called inside another's transaction) becomes a SAVEPOINT, so the inner
  // part commits or rolls back with the outer one.
  mNested = sqlite3_get_autocommit(mDb.handle()) == 0;
  mDb.exec(mNested ? "SAVEPOINT rigtwin_nested" : "BEGIN IMMEDIATE");
}

Transaction::~Transaction() {
  if (mOpen) {
    // Never throws from a destructor: a failed rollback leaves SQLite's own automatic rollback.
    sqlite3_exec(mDb.handle(), mNested ? "ROLLBACK TO rigtwin_nested; RELEASE rigtwin_nested" : "ROLLBACK",
                 nullptr, nullptr, nullptr);
  }
}

void Transaction::commit() {
  mDb.exec(mNested ? "RELEASE rigtwin_nested" : "COMMIT");
  mOpen = false;
}

void Transaction::rollback() {
  mOpen = false;
  mDb.exec(mNested ? "ROLLBACK TO rigtwin_nested; RELEASE rigtwin_nested" : "ROLLBACK");
}

}  // namespace rigtwin::db
