// Liveness of sensor-run recorders through kernel-held locks (see run_liveness.hpp).
#include "rigtwin/db/run_liveness.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <utility>

#include "rigtwin/db/sqlite.hpp"

namespace rigtwin::db {
namespace {

bool is_memory(const std::string& file) {
  return file.empty() || file == ":memory:" || file.starts_with("file::memory:");
}

// In-memory databases: the register lives in this process (a :memory: file is private to one
// connection, so no other process can record into it).
std::mutex gMemoryMutex;
std::set<std::pair<sqlite3*, std::int64_t>> gMemoryLive;

struct flock byte_of(std::int64_t run_id, short type) {
  struct flock fl {};
  fl.l_type = type;
  fl.l_whence = SEEK_SET;
  fl.l_start = static_cast<off_t>(run_id);
  fl.l_len = 1;
  fl.l_pid = 0;  // required for OFD locks
  return fl;
}

}  // namespace

std::string liveness_file(const std::string& db_file) { return db_file + "-live"; }

RunLivenessLock::RunLivenessLock(sqlite3* db, const std::string& db_file, std::int64_t run_id) : mRunId(run_id) {
  if (is_memory(db_file)) {
    const std::lock_guard lock(gMemoryMutex);
    if (!gMemoryLive.emplace(db, run_id).second)
      throw Error(SQLITE_BUSY, db_file, db_file + ": sensor run " + std::to_string(run_id) + " already has a recorder");
    mMemoryDb = db;
    return;
  }
  const std::string file = liveness_file(db_file);
  mFd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (mFd < 0)
    throw Error(SQLITE_CANTOPEN, db_file, file + ": cannot create the recorder lock file (" + std::strerror(errno) + ")");
  struct flock fl = byte_of(run_id, F_WRLCK);
  if (::fcntl(mFd, F_OFD_SETLK, &fl) != 0) {
    const int err = errno;
    ::close(mFd);
    mFd = -1;
    throw Error(SQLITE_BUSY, db_file, file + ": cannot lock sensor run " + std::to_string(run_id) + " (" +
                                          std::strerror(err) + "); another recorder holds it");
  }
}

RunLivenessLock::~RunLivenessLock() { release(); }

RunLivenessLock::RunLivenessLock(RunLivenessLock&& other) noexcept
    : mFd(std::exchange(other.mFd, -1)), mMemoryDb(std::exchange(other.mMemoryDb, nullptr)), mRunId(other.mRunId) {}

RunLivenessLock& RunLivenessLock::operator=(RunLivenessLock&& other) noexcept {
  if (this != &other) {
    release();
    mFd = std::exchange(other.mFd, -1);
    mMemoryDb = std::exchange(other.mMemoryDb, nullptr);
    mRunId = other.mRunId;
  }
  return *this;
}

void RunLivenessLock::release() noexcept {
  if (mFd >= 0) ::close(mFd);  // closing the only descriptor drops the OFD lock
  mFd = -1;
  if (mMemoryDb) {
    const std::lock_guard lock(gMemoryMutex);
    gMemoryLive.erase({mMemoryDb, mRunId});
    mMemoryDb = nullptr;
  }
}

bool run_has_live_recorder(sqlite3* db, const std::string& db_file, std::int64_t run_id) {
  if (is_memory(db_file)) {
    const std::lock_guard lock(gMemoryMutex);
    return gMemoryLive.count({db, run_id}) > 0;
  }
  // A fresh open file description: OFD locks conflict even with this process's own writers.
  const int fd = ::open(liveness_file(db_file).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // no lock file: no recorder ever took a lock (or a pre-v4 rigtwin)
  struct flock fl = byte_of(run_id, F_WRLCK);
  const int rc = ::fcntl(fd, F_OFD_GETLK, &fl);
  ::close(fd);
  return rc == 0 && fl.l_type != F_UNLCK;
}

}  // namespace rigtwin::db
