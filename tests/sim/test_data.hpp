#pragma once
// The folders the file-reading sim tests read from: tests/sim/data (RIGTWIN_SIM_TEST_DATA, an
// absolute path from tests/sim/CMakeLists.txt) and examples/scenes. One definition for all of
// them: test_sim is a unity build, whose files must not define the same name twice.
#include <filesystem>

namespace rigtwin::sim::test {

inline const std::filesystem::path cData = RIGTWIN_SIM_TEST_DATA;
inline const std::filesystem::path cExamples = cData / ".." / ".." / ".." / "examples" / "scenes";

}  // namespace rigtwin::sim::test
