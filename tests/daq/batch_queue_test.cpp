// The bounded queue between a source's reader and the database writer (batch_queue.hpp): order,
// byte accounting, a full queue that makes the producer wait instead of dropping, and a failed
// consumer that releases a waiting producer. Real threads (run under TSan by
// scripts/run-sanitizers.sh).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "rigtwin/daq/batch_queue.hpp"

namespace rigtwin::daq {
namespace {

using namespace std::chrono_literals;

ReadBatch rows(std::int64_t first, std::size_t n) {
  ReadBatch b;
  b.samples.channels = {*parse_channel("top.z")};
  for (std::size_t i = 0; i < n; ++i) {
    b.samples.ticks.push_back(first + static_cast<std::int64_t>(i));
    b.samples.values_m.push_back(static_cast<double>(first) * 1e-6);
  }
  return b;
}

TEST(BatchQueue, KeepsOrderAndCountsBytes) {
  BatchQueue q(1 << 20);
  EXPECT_TRUE(q.push(rows(0, 10)).accepted);
  const auto r = q.push(rows(10, 5));
  EXPECT_EQ(r.bytes_after, 15u * 16u);  // tick + one value per row
  EXPECT_EQ(q.bytes(), 240u);
  auto a = q.pop(0ms);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->samples.ticks.front(), 0);
  auto b = q.pop(0ms);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->samples.ticks.front(), 10);
  EXPECT_EQ(q.bytes(), 0u);
  EXPECT_EQ(q.high_water_bytes(), 240u);
  EXPECT_FALSE(q.pop(10ms));
  EXPECT_FALSE(q.drained());
  q.close();
  EXPECT_TRUE(q.drained());
}

TEST(BatchQueue, AFullQueueMakesTheProducerWaitAndNothingIsDropped) {
  BatchQueue q(16 * 100);  // room for 100 rows
  constexpr int cBatches = 400;
  constexpr std::size_t cRows = 30;
  std::atomic<std::int64_t> waited_us{0};
  std::thread producer([&] {
    for (int i = 0; i < cBatches; ++i) {
      const auto r = q.push(rows(i * static_cast<std::int64_t>(cRows), cRows));
      ASSERT_TRUE(r.accepted);
      EXPECT_LE(r.bytes_after, q.capacity_bytes());
      waited_us += std::chrono::duration_cast<std::chrono::microseconds>(r.waited).count();
    }
    q.close();
  });
  std::int64_t next = 0;
  while (true) {
    auto b = q.pop(1000ms);
    if (!b) {
      if (q.drained()) break;
      continue;
    }
    std::this_thread::sleep_for(100us);  // a consumer slower than the producer
    for (auto t : b->samples.ticks) ASSERT_EQ(t, next++);
  }
  producer.join();
  EXPECT_EQ(next, cBatches * static_cast<std::int64_t>(cRows));
  EXPECT_GT(waited_us.load(), 0);  // the producer did wait
  EXPECT_LE(q.high_water_bytes(), q.capacity_bytes());
}

TEST(BatchQueue, ABatchLargerThanTheCapacityStillPassesAnEmptyQueue) {
  BatchQueue q(16);
  EXPECT_TRUE(q.push(rows(0, 1000)).accepted);
  EXPECT_EQ(q.pop(0ms)->samples.rows(), 1000u);
}

TEST(BatchQueue, AFailedConsumerReleasesAWaitingProducer) {
  BatchQueue q(16 * 10);
  ASSERT_TRUE(q.push(rows(0, 10)).accepted);  // full
  std::atomic<bool> refused{false};
  std::thread producer([&] { refused = !q.push(rows(10, 10)).accepted; });
  std::this_thread::sleep_for(50ms);
  q.fail();
  producer.join();
  EXPECT_TRUE(refused.load());
}

}  // namespace
}  // namespace rigtwin::daq
