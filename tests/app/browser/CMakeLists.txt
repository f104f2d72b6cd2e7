# The demo's real report in headless Chromium: minutes, and it needs the `chromium` package, so it
# is labelled long (out of the default `ctest --preset ci`) and browser: run it with
# `scripts/run-browser-tests.sh` (installs chromium) or `ctest --test-dir build -L browser`.
rigtwin_add_test(test_app_browser SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/demo_report_browser_test.cpp
  LABELS "long;browser" TIMEOUT 900)
target_compile_definitions(test_app_browser PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>"
  RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_app_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(test_app_browser rigtwin)
# The live monitor's page (issue 17) driven over Chromium's DevTools protocol while a replay
# records: charts with data, A and f as the log's within u, still updating, latency <= 1 s, a
# screenshot that is not blank. Python's standard library only; 77 = no chromium (skipped).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME MonitorPageBrowser.LivePageShowsTheReplayedLogsVibration
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/monitor_page_browser.py
                   --rigtwin $<TARGET_FILE:rigtwin>)
  set_tests_properties(MonitorPageBrowser.LivePageShowsTheReplayedLogsVibration PROPERTIES
    LABELS "long;browser" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
