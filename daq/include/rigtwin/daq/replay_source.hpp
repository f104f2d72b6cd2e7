#pragma once
// replay:FILE?speed=1|max&block_rows=4096 — a recorded log (log_format.hpp) read back in place of
// hardware, paced at real time x speed (time_s of the rows against a steady clock) or, with
// speed=max, as fast as it can be read.
#include <chrono>
#include <fstream>
#include <optional>
#include <string>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/daq/uri.hpp"

namespace rigtwin::daq {

class ReplaySource final : public SampleSource {
 public:
  /// Throws rigtwin::InputError for a bad option.
  explicit ReplaySource(SourceUri inUri);
  /// Opens the file and reads up to the header: a missing file or bad header throws InputError.
  void start() override;
  ReadBatch read(std::chrono::milliseconds timeout) override;
  void stop() override;
  [[nodiscard]] std::vector<Channel> channels() const override { return mParser.channels(); }
  [[nodiscard]] double tick_resolution_s() const override { return mParser.tick_resolution_s(); }
  [[nodiscard]] LogMetadata metadata() const override { return mParser.metadata(); }
  [[nodiscard]] std::string uri() const override { return mUri.text; }
  /// Real-time multiplier; nullopt = as fast as possible.
  [[nodiscard]] std::optional<double> speed() const noexcept { return mSpeed; }

 private:
  bool read_line();  // into mLine; false at end of file

  SourceUri mUri;
  std::optional<double> mSpeed;
  std::size_t mBlockRows = 4096;
  std::ifstream mIn;
  std::string mLine;
  LogLineParser mParser;
  ReadBatch mPending;      // parsed but not yet due (paced replay) or read by start()
  bool mEof = false;
  bool mStopped = false;
  bool mPacingStarted = false;
  std::int64_t mFirstTick = 0;
  std::chrono::steady_clock::time_point mWallStart{};
};

}  // namespace rigtwin::daq
