// Fuzz target: the CSV log/stream line parser (LogLineParser) fed line by line, and the same
// bytes through LineDecoder in uneven chunks (the serial/TCP path, partial lines, reconnects).
#include <cmath>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "rigtwin/daq/line_decoder.hpp"
#include "rigtwin/daq/log_format.hpp"

using namespace rigtwin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = fuzz::as_text(data, size);
  fuzz::expect_only_input_errors([&] {
    daq::LogLineParser parser("fuzz.csv");
    daq::ReadBatch out;
    fuzz::for_each_line(text, [&](std::string_view line) { parser.feed(line, out); });
    parser.finish(out);
    // Invariants every accepted row keeps: one value per channel, no non-finite reading except
    // NaN (a missing value), error line numbers inside the input.
    if (out.samples.values_m.size() != out.samples.ticks.size() * parser.channels().size()) std::abort();
    for (double v : out.samples.values_m) {
      if (std::isinf(v)) std::abort();
    }
    for (const auto& e : out.errors) {
      if (e.line_number < 1 || e.line_number > parser.line_number() || e.raw.size() > daq::kMaxLineLength) std::abort();
    }
  });
  fuzz::expect_only_input_errors([&] {
    daq::LineDecoder decoder{daq::LogLineParser("fuzz:stream")};
    daq::ReadBatch out;
    std::size_t chunk = 1 + (size > 0 ? data[0] % 61 : 0);
    for (std::size_t off = 0; off < size; off += chunk) {
      decoder.feed_bytes(text.substr(off, chunk), out);
      if (off % 7 == 3) decoder.connection_lost(out);
    }
    decoder.finish(out);
  });
  return 0;
}
