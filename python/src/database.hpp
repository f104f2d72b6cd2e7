#pragma once
// rigtwin.Database: one SQLite file opened through rigtwin::db, read by the methods below. Every
// method copies what it returns into Python objects (dicts, lists, numpy arrays), so nothing
// refers back into the connection. Calls hold the GIL: a connection is used by one thread at a
// time, which the GIL guarantees without a lock of our own.
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::python {

namespace py = pybind11;

class Database {
 public:
  /// Opens `path` for reading. read_only = false (the default): read-write, so a file of an older
  /// schema is migrated (as every rigtwin command does), falling back to read-only when the file
  /// is not writable; read_only = true: never written, a file needing migration is refused.
  Database(const std::string& path, bool read_only);

  [[nodiscard]] const std::string& path() const noexcept { return mPath; }
  [[nodiscard]] bool closed() const noexcept { return !mConn.has_value(); }
  [[nodiscard]] int schema_version();
  void close() noexcept { mConn.reset(); }

  [[nodiscard]] py::list experiments();
  [[nodiscard]] py::dict experiment(std::int64_t id);
  [[nodiscard]] py::list sensor_runs();
  [[nodiscard]] py::dict sensor_run(std::int64_t id);
  [[nodiscard]] py::list simulations();
  [[nodiscard]] py::dict simulation(std::int64_t id);
  [[nodiscard]] py::dict simulation_series(std::int64_t id);

 private:
  db::Connection& conn();  ///< ValueError("database: closed") after close()
  std::string mPath;
  std::optional<db::Connection> mConn;
};

void bind_database(py::module_& m);

}  // namespace rigtwin::python
