# CLI tests: run the real build/rigtwin as a child process, check exit codes, stdout and files.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(TEST_SOURCES)
  rigtwin_add_test(test_app SOURCES ${TEST_SOURCES} DEPS rigtwin::model rigtwin::db nlohmann_json::nlohmann_json
    LABELS "cli;app" TIMEOUT 300)
  target_compile_definitions(test_app PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>"
    RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(test_app rigtwin)
  # The report renderer is unit-tested in-process (report_test.cpp).
  target_sources(test_app PRIVATE ${PROJECT_SOURCE_DIR}/app/src/report_svg.cpp
    ${PROJECT_SOURCE_DIR}/app/src/report_figures.cpp ${PROJECT_SOURCE_DIR}/app/src/report_tables.cpp
    ${PROJECT_SOURCE_DIR}/app/src/report_html.cpp)
  target_include_directories(test_app PRIVATE ${PROJECT_SOURCE_DIR}/app/src)
endif()
