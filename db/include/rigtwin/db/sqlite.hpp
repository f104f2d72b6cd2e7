#pragma once
// Thin RAII wrappers over the SQLite C API, in the spirit of SQLiteCpp: a Connection (opened
// with foreign keys on, WAL and synchronous=NORMAL), prepared Statements bound by index or name
// (values are always bound, never spliced into SQL text), and a Transaction that rolls back in
// its destructor unless committed. Every failure throws db::Error with the SQLite result code
// and the database file's name.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace rigtwin::db {

/// An SQLite failure: `code()` is the extended result code (SQLITE_BUSY, SQLITE_READONLY, ...),
/// `file()` the database it happened on. what() = "<file>: <message> (<sqlite errstr>)".
class Error : public std::runtime_error {
 public:
  Error(int code, std::string file, const std::string& message);
  [[nodiscard]] int code() const noexcept { return mCode; }          ///< extended result code
  [[nodiscard]] int primary_code() const noexcept { return mCode & 0xff; }
  [[nodiscard]] const std::string& file() const noexcept { return mFile; }

 private:
  int mCode;
  std::string mFile;
};

enum class OpenMode {
  read_write_create,  ///< create the file if missing (experiment add, daq record)
  read_write,         ///< the file must exist
  read_only,          ///< the file must exist; nothing is written (not even the WAL pragma)
};

class Statement;

class Connection {
 public:
  /// Opens `file` (":memory:" for an in-memory database). Sets busy_timeout, foreign_keys=ON and,
  /// for writable file databases, journal_mode=WAL and synchronous=NORMAL. A missing file (modes
  /// other than read_write_create), a file without write permission (writable modes; the mode
  /// bits are honoured even for root) or a file that is not a database throws db::Error with a
  /// message saying so.
  explicit Connection(const std::string& file, OpenMode mode = OpenMode::read_write_create,
                      int busy_timeout_ms = 5000);
  ~Connection();
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs one or more SQL statements without parameters (schema scripts, pragmas). Never use
  /// it with text built from values: bind them through a Statement.
  void exec(std::string_view sql);
  [[nodiscard]] Statement prepare(std::string_view sql);

  [[nodiscard]] std::int64_t last_insert_rowid() const noexcept;
  [[nodiscard]] int changes() const noexcept;  ///< rows changed by the last statement
  [[nodiscard]] bool read_only() const noexcept { return mMode == OpenMode::read_only; }
  [[nodiscard]] const std::string& file() const noexcept { return mFile; }
  [[nodiscard]] sqlite3* handle() const noexcept { return mDb; }

  /// Throws db::Error for `rc` with sqlite3_errmsg of this connection and `context`.
  [[noreturn]] void fail(int rc, std::string_view context) const;

 private:
  sqlite3* mDb = nullptr;
  std::string mFile;
  OpenMode mMode = OpenMode::read_write_create;
};

/// A prepared statement. Parameter indices are 1-based (SQLite), column indices 0-based.
class Statement {
 public:
  Statement(Connection& db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view text);             ///< copied (SQLITE_TRANSIENT)
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) { return bind(index, std::string_view(text)); }
  Statement& bind_blob(int index, std::span<const unsigned char> bytes);  ///< copied
  Statement& bind_null(int index);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }
  /// Named parameters (":name", "@name" or "$name", the prefix included).
  template <class T>
  Statement& bind(const char* name, const T& value) { return bind(parameter_index(name), value); }
  Statement& bind_null(const char* name) { return bind_null(parameter_index(name)); }
  [[nodiscard]] int parameter_index(const char* name) const;

  /// Steps once: true if a row is available, false when done. Throws db::Error otherwise.
  bool step();
  /// Steps to completion (INSERT/UPDATE/DELETE), then resets so the statement can be reused.
  void run();
  void reset();           ///< ready to step again; keeps the bindings
  void clear_bindings();  ///< all parameters back to NULL

  [[nodiscard]] int column_count() const noexcept;
  [[nodiscard]] bool is_null(int column) const noexcept;
  [[nodiscard]] std::int64_t column_int64(int column) const noexcept;
  [[nodiscard]] double column_double(int column) const noexcept;
  [[nodiscard]] std::string column_text(int column) const;
  [[nodiscard]] std::span<const unsigned char> column_blob(int column) const noexcept;  ///< valid until the next step
  [[nodiscard]] std::optional<std::int64_t> column_optional_int64(int column) const noexcept;
  [[nodiscard]] std::optional<double> column_optional_double(int column) const noexcept;

 private:
  void check_bind(int rc, int index);
  Connection* mDb = nullptr;
  sqlite3_stmt* mStmt = nullptr;
};

/// BEGIN IMMEDIATE (takes the write lock at once, so a busy database fails here, not half-way);
/// the destructor rolls back unless commit() was called. Inside an open transaction it becomes a
/// SAVEPOINT, committed or rolled back with the outer transaction.
class Transaction {
 public:
  explicit Transaction(Connection& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();
  void rollback();

 private:
  Connection& mDb;
  bool mOpen = true;
  bool mNested = false;
};

}  // namespace rigtwin::db
