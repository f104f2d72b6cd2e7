#pragma once
// A bounded queue of ReadBatches between the thread that reads a source and the thread that
// writes them to the database. Bounded in bytes, it never drops: a producer finding it full
// waits (the source is then read no faster than the database takes it, and the wait is
// reported as back-pressure by the caller). A batch larger than the whole capacity is still
// accepted into an empty queue, so nothing can deadlock on size.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

#include "rigtwin/daq/sample.hpp"

namespace rigtwin::daq {

/// Memory a batch holds in the queue (samples, raw lines, event texts), in bytes.
[[nodiscard]] std::size_t batch_bytes(const ReadBatch& inBatch) noexcept;

class BatchQueue {
 public:
  struct PushResult {
    bool accepted = false;                          ///< false once the consumer has failed
    std::chrono::steady_clock::duration waited{};   ///< time spent waiting for room
    std::size_t bytes_after = 0;                    ///< queued bytes right after this push
  };

  explicit BatchQueue(std::size_t inCapacityBytes);

  /// Appends `inBatch`, waiting while the queue is full. Returns accepted = false (and keeps
  /// nothing) after fail() — the consumer is gone and the producer should stop.
  PushResult push(ReadBatch&& inBatch);
  /// Waits up to `inTimeout` for a batch. nullopt on timeout, or when closed and drained
  /// (then drained() is true).
  [[nodiscard]] std::optional<ReadBatch> pop(std::chrono::milliseconds inTimeout);
  /// Producer: nothing more will come; pop() returns what is left, then reports drained.
  void close();
  /// Consumer: it cannot go on; wakes a waiting producer, whose push() then refuses.
  void fail();

  [[nodiscard]] bool drained() const;
  [[nodiscard]] std::size_t bytes() const;
  [[nodiscard]] std::size_t capacity_bytes() const noexcept { return mCapacity; }
  [[nodiscard]] std::size_t high_water_bytes() const;  ///< the most ever queued

 private:
  const std::size_t mCapacity;
  mutable std::mutex mMutex;
  std::condition_variable mNotEmpty;
  std::condition_variable mNotFull;
  std::deque<std::pair<ReadBatch, std::size_t>> mItems;
  std::size_t mBytes = 0;
  std::size_t mHighWater = 0;
  bool mClosed = false;
  bool mFailed = false;
};

}  // namespace rigtwin::daq
