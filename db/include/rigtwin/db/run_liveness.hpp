#pragma once
// Which 'running' sensor runs still have a live recorder. A recorder killed with SIGKILL cannot
// say it stopped, so liveness is what the kernel knows: every SensorRunWriter holds an
// open-file-description lock (F_OFD_SETLK) on byte `run_id` of the side file "<db>-live". The
// kernel drops the lock the moment the process dies, however it dies, so a run whose byte is
// unlocked has no recorder; a run whose byte is locked is being recorded right now, by this or
// another process, and must not be marked aborted. Unlike a pid (reused, meaningless in another
// PID namespace) or a heartbeat (a stalled recorder looks dead, a threshold delays detection),
// the lock is exact and immediate. In-memory databases, private to their connection, keep the
// same register in process memory.
#include <cstdint>
#include <string>

struct sqlite3;

namespace rigtwin::db {

/// "<db file>-live", the lock file beside the database (like SQLite's own -wal and -shm).
[[nodiscard]] std::string liveness_file(const std::string& db_file);

/// Held by the recorder of one run for as long as it records (move-only).
class RunLivenessLock {
 public:
  RunLivenessLock() = default;
  /// Takes the lock for `run_id` of `db_file` (`db` identifies an in-memory database). Throws
  /// db::Error if the lock file cannot be created or the byte is already locked (another live
  /// recorder claims the same run id).
  RunLivenessLock(sqlite3* db, const std::string& db_file, std::int64_t run_id);
  ~RunLivenessLock();
  RunLivenessLock(RunLivenessLock&& other) noexcept;
  RunLivenessLock& operator=(RunLivenessLock&& other) noexcept;
  RunLivenessLock(const RunLivenessLock&) = delete;
  RunLivenessLock& operator=(const RunLivenessLock&) = delete;
  void release() noexcept;

 private:
  int mFd = -1;
  sqlite3* mMemoryDb = nullptr;
  std::int64_t mRunId = 0;
};

/// True if some process (this one included) holds the lock of `run_id`.
[[nodiscard]] bool run_has_live_recorder(sqlite3* db, const std::string& db_file, std::int64_t run_id);

}  // namespace rigtwin::db
