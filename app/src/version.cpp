// See version.hpp. The only file that reads the build's version macros (app/CMakeLists.txt).
#include "version.hpp"

#ifndef RIGTWIN_GIT_COMMIT
#define RIGTWIN_GIT_COMMIT "unknown"
#endif

namespace rigtwin::app {

std::string code_version() { return std::string(RIGTWIN_VERSION) + "+g" + RIGTWIN_GIT_COMMIT; }

}  // namespace rigtwin::app
