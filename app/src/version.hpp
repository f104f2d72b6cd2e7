#pragma once
// The version this executable reports (`--version`) and stamps into every stored simulation's
// code_version and content hash: "0.1.0+g<commit>", from the commit at configure time.
#include <string>

namespace rigtwin::app {

[[nodiscard]] std::string code_version();

}  // namespace rigtwin::app
