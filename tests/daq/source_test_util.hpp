#pragma once
// Shared by the source tests: read a source until a condition holds or a deadline passes, so
// every io test is bounded in time.
#include <chrono>
#include <functional>

#include "rigtwin/daq/source.hpp"

namespace rigtwin::daq::test {

struct Collected {
  SampleBlock samples;
  std::vector<StreamEvent> events;
  std::vector<LineError> errors;
  bool finished = false;

  void add(ReadBatch&& b) {
    samples.append(b.samples);
    events.insert(events.end(), b.events.begin(), b.events.end());
    errors.insert(errors.end(), b.errors.begin(), b.errors.end());
    finished = finished || b.finished;
  }
  [[nodiscard]] std::size_t count(EventKind kind) const {
    std::size_t n = 0;
    for (const auto& e : events) n += e.kind == kind ? 1 : 0;
    return n;
  }
};

/// Reads in 20 ms slices until `done(collected)` or `limit` passes; returns whether done.
inline bool read_until(SampleSource& src, Collected& c, const std::function<bool(const Collected&)>& done,
                       std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    c.add(src.read(std::chrono::milliseconds(20)));
    if (done(c)) return true;
    if (c.finished) return done(c);
  }
  return done(c);
}

}  // namespace rigtwin::daq::test
