// See db_cli.hpp.
#include "db_cli.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

db::Connection open_db_for_write(const std::string& file) {
  return db::open_database(file, db::OpenMode::read_write_create);
}

db::Connection open_db_for_read(const std::string& file) {
  const bool writable = ::access(file.c_str(), W_OK) == 0;
  try {
    return db::open_database(file, writable ? db::OpenMode::read_write : db::OpenMode::read_only);
  } catch (const db::Error& e) {
    if (e.primary_code() != SQLITE_READONLY) throw;
    return db::open_database(file, db::OpenMode::read_only);
  }
}

void with_db_errors(const std::function<void()>& body) {
  try {
    body();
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
