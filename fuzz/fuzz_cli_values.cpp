// Fuzz target: every value parser behind a CLI flag. The first byte picks the parser, the rest is
// the flag's text: numbers (--mass-g), number lists (--heights-mm), source URIs (--source, down
// to the virtual rig's and the serial/TCP options, constructed but never opened) and the query
// syntax they share.
#include <cmath>
#include <cstdlib>
#include <string>

#include "cli_util.hpp"
#include "fuzz_common.hpp"
#include "rigtwin/daq/source.hpp"
#include "rigtwin/daq/uri.hpp"
#include "rigtwin/daq/virtual_rig.hpp"

using namespace rigtwin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  fuzz::expect_only_input_errors([&] {
    switch (data[0] % 6) {
      case 0: {
        const double v = app::parse_number(text, "--x");
        if (!std::isfinite(v)) std::abort();
        (void)app::require_positive(v, "--x");
        break;
      }
      case 1: {
        const auto v = app::parse_number_list(text, "--x");
        if (v.empty()) std::abort();
        for (double x : v) {
          if (!std::isfinite(x)) std::abort();
        }
        break;
      }
      case 2: (void)daq::parse_query(text, "fuzz"); break;
      case 3: {
        const auto uri = daq::parse_source_uri("virtual:?" + std::string(text));
        (void)daq::virtual_rig_config_from_uri(uri);
        break;
      }
      case 4: {
        // Only the constructors: no file, device or socket is opened before start().
        const auto uri = daq::parse_source_uri(text);
        if (uri.scheme == "tcp" || uri.scheme == "serial" || uri.scheme == "virtual") (void)daq::open_source(text);
        break;
      }
      default: (void)app::require_non_negative(app::parse_number(text, "--x"), "--x"); break;
    }
  });
  return 0;
}
