# The demo's real report in headless Chromium: minutes, and it needs the `chromium` package, so it
# is labelled long (out of the default `ctest --preset ci`) and browser: run it with
# `scripts/run-browser-tests.sh` (installs chromium) or `ctest --test-dir build -L browser`.
rigtwin_add_test(test_app_browser SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/demo_report_browser_test.cpp
  LABELS "long;browser" TIMEOUT 900)
target_compile_definitions(test_app_browser PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>"
  RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_app_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(test_app_browser rigtwin)
