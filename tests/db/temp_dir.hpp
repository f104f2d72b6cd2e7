#pragma once
// A fresh temporary directory for the db tests (real files), removed at scope exit.
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace rigtwin::test {

struct DbTempDir {
  std::filesystem::path path;
  DbTempDir() {
    char tpl[] = "/tmp/rigtwin-db-test-XXXXXX";
    path = ::mkdtemp(tpl);
  }
  ~DbTempDir() {
    std::error_code ec;
    std::filesystem::permissions(path, std::filesystem::perms::owner_all, ec);
    std::filesystem::remove_all(path, ec);
  }
  [[nodiscard]] std::string file(const std::string& name = "test.db") const { return (path / name).string(); }
  DbTempDir(const DbTempDir&) = delete;
  DbTempDir& operator=(const DbTempDir&) = delete;
};

}  // namespace rigtwin::test
