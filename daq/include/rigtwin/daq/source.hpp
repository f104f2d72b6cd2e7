#pragma once
// One interface for every displacement source, chosen by a URI (see uri.hpp):
//   serial:/dev/ttyUSB0?baud=115200&parity=none&format=csv|fixed&...   (serial_source.hpp)
//   tcp:HOST:PORT?format=csv|fixed&...                                  (tcp_source.hpp)
//   replay:FILE?speed=1|max                                             (replay_source.hpp)
//   virtual:?fx=30&ax_mm=0.5&...                                        (virtual_rig.hpp)
// The interface is virtual: a call hands over a block of samples, not one sample, so the
// indirection costs nothing that matters.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/daq/log_format.hpp"
#include "rigtwin/daq/sample.hpp"

namespace rigtwin::daq {

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  SampleSource() = default;
  SampleSource(const SampleSource&) = delete;
  SampleSource& operator=(const SampleSource&) = delete;

  /// Opens the device, connection or file. Throws rigtwin::InputError for bad input that no
  /// retry can fix (a missing replay file, a bad header); a device that is not there yet is
  /// retried by read() instead.
  virtual void start() = 0;
  /// Waits up to `timeout` for data and returns what arrived (possibly nothing). Returns
  /// `finished` once the source has no more to give. A bad header throws rigtwin::InputError.
  virtual ReadBatch read(std::chrono::milliseconds timeout) = 0;
  /// Closes the device; read() then returns finished.
  virtual void stop() = 0;

  /// Channels, once known (at start for replay, virtual and fixed-format sensors; after the
  /// header line for CSV streams).
  [[nodiscard]] virtual std::vector<Channel> channels() const = 0;
  [[nodiscard]] virtual double tick_resolution_s() const { return kDefaultTickResolution_s; }
  /// Metadata from the log or device ("# key: value" lines, the virtual rig's parameters).
  [[nodiscard]] virtual LogMetadata metadata() const { return {}; }
  [[nodiscard]] virtual std::string uri() const = 0;
};

/// Creates a source from its URI. Throws rigtwin::InputError("--source" or "<scheme>:?key", ...)
/// for an unknown scheme or option.
[[nodiscard]] std::unique_ptr<SampleSource> open_source(std::string_view uri);

}  // namespace rigtwin::daq
