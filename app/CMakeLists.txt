# The `rigtwin` command: one cmd_<name>.cpp per subcommand, flag parsing and output only; the
# work is done by the libraries (record, twin, report and below). Left at build/rigtwin.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(rigtwin ${APP_SOURCES})
target_link_libraries(rigtwin PRIVATE rigtwin::model rigtwin::sim rigtwin::daq rigtwin::db rigtwin::record
  rigtwin::twin rigtwin::report CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# The commit at configure time goes into every simulation's code_version (and its content hash,
# so a stored twin run is reused only by the same code; reconfigure after pulling).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE RIGTWIN_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RIGTWIN_GIT_COMMIT)
  set(RIGTWIN_GIT_COMMIT "unknown")
endif()
target_compile_definitions(rigtwin PRIVATE RIGTWIN_VERSION="${PROJECT_VERSION}" RIGTWIN_GIT_COMMIT="${RIGTWIN_GIT_COMMIT}"
  RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rigtwin_target_defaults(rigtwin)
set_target_properties(rigtwin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# One unity build of the command files (batches of 8): every cmd_*.cpp instantiates the same
# CLI11, nlohmann/json and fmt templates, and compiling each of them once per batch instead of once
# per file is most of the executable's build time (cmd_demo.cpp alone: 22 s, of which 18 s
# optimisation and code generation of those templates, GCC 12 -ftime-report).
set_target_properties(rigtwin PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
