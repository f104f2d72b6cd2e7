// Many twin runs at once (see batch.hpp).
#include "rigtwin/twin/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

namespace rigtwin::twin {

std::vector<TwinRunOutcome> run_batch(db::Connection& conn, const TwinContext& ctx, const SettledBedHandle& bed,
                                      const TwinOptions& o, const std::vector<TwinRunRequest>& requests,
                                      const BatchOptions& batch) {
  std::vector<BatchRun> items;
  items.reserve(requests.size());
  for (const TwinRunRequest& q : requests) items.push_back({&bed, q});
  return run_batch(conn, ctx, o, items, batch);
}

std::vector<TwinRunOutcome> run_batch(db::Connection& conn, const TwinContext& ctx, const TwinOptions& o,
                                      const std::vector<BatchRun>& items, const BatchOptions& batch) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<TwinRunOutcome> outcomes(items.size());
  std::vector<PreparedRun> runs;
  runs.reserve(items.size());
  std::vector<std::size_t> queue;  // indices still to run
  for (std::size_t i = 0; i < items.size(); ++i) {
    runs.push_back(prepare_run(ctx, *items[i].bed, items[i].options ? *items[i].options : o, items[i].request));
    if (std::optional<TwinRunOutcome> stored = find_stored_run(conn, runs.back())) {
      outcomes[i] = std::move(*stored);
    } else {
      queue.push_back(i);
    }
  }
  BatchProgress progress;
  progress.total = items.size();
  progress.stored = items.size() - queue.size();

  std::mutex mutex;  // guards conn, fraction, progress and the callbacks
  std::vector<double> fraction(items.size(), 0.0);
  auto report = [&] {  // with the lock held
    if (!batch.on_progress) return;
    double sum = 0.0;
    for (const std::size_t i : queue) sum += fraction[i];
    progress.fraction = queue.empty() ? 1.0 : sum / static_cast<double>(queue.size());
    progress.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    batch.on_progress(progress);
  };
  {
    const std::lock_guard lock(mutex);
    report();  // what was found stored, before any run starts
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr first_error;
  auto worker = [&] {
    for (std::size_t k = next++; k < queue.size(); k = next++) {
      const std::size_t i = queue[k];
      try {
        db::SimulationRecord record = simulate_run(ctx, *items[i].bed, items[i].options ? *items[i].options : o, runs[i], [&](double f, double) {
          const std::lock_guard lock(mutex);
          fraction[i] = std::min(f, 0.999);  // 1 only once stored
          report();
        });
        const std::lock_guard lock(mutex);
        outcomes[i].simulation_id = store_run(conn, record);
        outcomes[i].reused = false;
        outcomes[i].record = std::move(record);
        fraction[i] = 1.0;
        ++progress.finished;
        if (batch.on_stored) batch.on_stored(i, outcomes[i]);
        report();
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!first_error) first_error = std::current_exception();
        next = queue.size();  // stop handing out runs; finished ones stay stored
      }
    }
  };
  const int jobs = std::clamp(batch.jobs, 1, static_cast<int>(std::max<std::size_t>(1, queue.size())));
  if (jobs == 1) {
    worker();  // on the caller's thread: no thread for a batch of one
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (first_error) std::rethrow_exception(first_error);
  {
    const std::lock_guard lock(mutex);
    report();
  }
  return outcomes;
}

}  // namespace rigtwin::twin
