// Fuzz target: the scene parser, TOML text -> validated SceneSpec. File references resolve
// against an empty scratch folder (nothing there to read, nothing written).
#include <stdlib.h>

#include <filesystem>
#include <string>

#include "fuzz_common.hpp"
#include "rigtwin/sim/scene.hpp"

using namespace rigtwin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path base = [] {
    char tpl[] = "/tmp/rigtwin-fuzz-scene-XXXXXX";
    return std::filesystem::path(::mkdtemp(tpl));
  }();
  fuzz::expect_only_input_errors([&] { (void)sim::parse_scene(fuzz::as_text(data, size), "fuzz.toml", base); });
  return 0;
}
