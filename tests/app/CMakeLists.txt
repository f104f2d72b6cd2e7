# CLI tests: run the real build/rigtwin as a child process, check exit codes, stdout and files.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# *_long_test.cpp (label "long": the one-hour nine-channel 5 kHz replay) form test_app_long.
file(GLOB LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_long_test.cpp)
if(LONG_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${LONG_TEST_SOURCES})
  rigtwin_add_test(test_app_long SOURCES ${LONG_TEST_SOURCES} DEPS rigtwin::model rigtwin::db rigtwin::daq
    LABELS "long;cli;app" TIMEOUT 1800)
  target_compile_definitions(test_app_long PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>")
  target_include_directories(test_app_long PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(test_app_long rigtwin)
endif()
if(TEST_SOURCES)
  rigtwin_add_test(test_app SOURCES ${TEST_SOURCES} DEPS rigtwin::model rigtwin::db rigtwin::daq rigtwin::twin
    nlohmann_json::nlohmann_json PkgConfig::HDF5 LABELS "cli;app" TIMEOUT 900)
  target_compile_definitions(test_app PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>"
    RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # In unity batches of 6 like every test executable (rigtwin_add_test): the CLI tests share gtest,
  # nlohmann/json and their fixtures, whose instantiations were most of each file's compile time.
  target_include_directories(test_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
  add_dependencies(test_app rigtwin)
endif()
# The static half of the security promises (scripts/check-safety.sh): no shell or exec, no
# listening socket, SQL values only through bound parameters.
add_test(NAME safety_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-safety.sh)
set_tests_properties(safety_check PROPERTIES LABELS "unit;security" TIMEOUT 60)
# The demo's real report in headless Chromium (own folder, so its labels stay its own).
add_subdirectory(browser)
