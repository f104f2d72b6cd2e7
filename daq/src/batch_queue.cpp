// Bounded, never-dropping queue between a source's reader and the database writer.
#include "rigtwin/daq/batch_queue.hpp"

#include <algorithm>
#include <utility>

namespace rigtwin::daq {

std::size_t batch_bytes(const ReadBatch& inBatch) noexcept {
  std::size_t n = inBatch.samples.ticks.size() * sizeof(std::int64_t) + inBatch.samples.values_m.size() * sizeof(double);
  for (const auto& e : inBatch.errors) n += e.raw.size() + e.reason.size() + sizeof(LineError);
  for (const auto& e : inBatch.events) n += e.detail.size() + sizeof(StreamEvent);
  return n;
}

BatchQueue::BatchQueue(std::size_t inCapacityBytes) : mCapacity(std::max<std::size_t>(1, inCapacityBytes)) {}

BatchQueue::PushResult BatchQueue::push(ReadBatch&& inBatch) {
  PushResult r;
  const std::size_t size = batch_bytes(inBatch);
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock lock(mMutex);
  mNotFull.wait(lock, [&] { return mFailed || mItems.empty() || mBytes + size <= mCapacity; });
  r.waited = std::chrono::steady_clock::now() - start;
  if (mFailed) return r;
  mItems.emplace_back(std::move(inBatch), size);
  mBytes += size;
  mHighWater = std::max(mHighWater, mBytes);
  r.accepted = true;
  r.bytes_after = mBytes;
  lock.unlock();
  mNotEmpty.notify_one();
  return r;
}

std::optional<ReadBatch> BatchQueue::pop(std::chrono::milliseconds inTimeout) {
  std::unique_lock lock(mMutex);
  if (!mNotEmpty.wait_for(lock, inTimeout, [&] { return mClosed || !mItems.empty(); })) return std::nullopt;
  if (mItems.empty()) return std::nullopt;  // closed and drained
  ReadBatch b = std::move(mItems.front().first);
  mBytes -= mItems.front().second;
  mItems.pop_front();
  lock.unlock();
  mNotFull.notify_all();
  return b;
}

void BatchQueue::close() {
  {
    const std::lock_guard lock(mMutex);
    mClosed = true;
  }
  mNotEmpty.notify_all();
}

void BatchQueue::fail() {
  {
    const std::lock_guard lock(mMutex);
    mFailed = true;
  }
  mNotFull.notify_all();
}

bool BatchQueue::drained() const {
  const std::lock_guard lock(mMutex);
  return mClosed && mItems.empty();
}

std::size_t BatchQueue::bytes() const {
  const std::lock_guard lock(mMutex);
  return mBytes;
}

std::size_t BatchQueue::high_water_bytes() const {
  const std::lock_guard lock(mMutex);
  return mHighWater;
}

}  // namespace rigtwin::daq
