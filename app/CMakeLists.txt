# The `rigtwin` command: one cmd_<name>.cpp per subcommand, flag parsing and output only; the
# work is done by the libraries (record, twin, report and below). Left at build/rigtwin.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(rigtwin ${APP_SOURCES})
target_link_libraries(rigtwin PRIVATE rigtwin::model rigtwin::sim rigtwin::daq rigtwin::db rigtwin::record
  rigtwin::twin rigtwin::report rigtwin::monitor CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# The commit at configure time goes into every simulation's code_version (and its content hash,
# so a stored twin run is reused only by the same code; reconfigure after pulling).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE RIGTWIN_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RIGTWIN_GIT_COMMIT)
  set(RIGTWIN_GIT_COMMIT "unknown")
endif()
# RIGTWIN_DATA_DIR: the bundled data relative to the command (bin/ -> share/rigtwin), so an
# installed or relocated tree finds its own examples before the source tree it was built from.
file(RELATIVE_PATH RIGTWIN_BIN_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/rigtwin)
target_compile_definitions(rigtwin PRIVATE RIGTWIN_VERSION="${PROJECT_VERSION}" RIGTWIN_GIT_COMMIT="${RIGTWIN_GIT_COMMIT}"
  RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RIGTWIN_BIN_TO_DATA="${RIGTWIN_BIN_TO_DATA}")
rigtwin_target_defaults(rigtwin)
set_target_properties(rigtwin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# One unity build of the command files (batches of 8): every cmd_*.cpp instantiates the same
# CLI11, nlohmann/json and fmt templates, and compiling each of them once per batch instead of once
# per file is most of the executable's build time (cmd_demo.cpp alone: 22 s, of which 18 s
# optimisation and code generation of those templates, GCC 12 -ftime-report).
set_target_properties(rigtwin PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
install(TARGETS rigtwin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# Man pages from --help (cmake/RigtwinMan.cmake), built with the command and installed under
# share/man/man1 where help2man is there (scripts/install-deps.sh installs it).
find_program(RIGTWIN_HELP2MAN help2man)
if(RIGTWIN_HELP2MAN)
  set(RIGTWIN_MAN_DIR ${PROJECT_BINARY_DIR}/man)
  add_custom_command(OUTPUT ${RIGTWIN_MAN_DIR}/rigtwin.1
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:rigtwin> -DHELP2MAN=${RIGTWIN_HELP2MAN} -DOUT=${RIGTWIN_MAN_DIR}
            -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/RigtwinMan.cmake
    DEPENDS rigtwin ${PROJECT_SOURCE_DIR}/cmake/RigtwinMan.cmake
    COMMENT "Man pages from rigtwin --help (help2man)")
  add_custom_target(man ALL DEPENDS ${RIGTWIN_MAN_DIR}/rigtwin.1)
  install(DIRECTORY ${RIGTWIN_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime
          FILES_MATCHING PATTERN "*.1")
else()
  message(STATUS "rigtwin: help2man not found, no man pages (apt-get install help2man)")
endif()
