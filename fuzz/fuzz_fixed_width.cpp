// Fuzz target: the fixed-width / field-indexed sensor parser. The first input line is the spec
// (the URI query syntax: fields=top.z:1&rate_hz=1000...), the rest are sensor lines.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "rigtwin/daq/fixed_width.hpp"

using namespace rigtwin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text = fuzz::as_text(data, size);
  const auto nl = text.find('\n');
  const std::string_view spec_text = text.substr(0, nl);
  text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
  fuzz::expect_only_input_errors([&] {
    daq::FixedWidthParser parser(daq::parse_fixed_width_spec(spec_text, "fuzz"));
    daq::ReadBatch out;
    fuzz::for_each_line(text, [&](std::string_view line) { parser.feed(line, out); });
    parser.finish(out);
    if (out.samples.values_m.size() != out.samples.ticks.size() * parser.channels().size()) std::abort();
  });
  return 0;
}
