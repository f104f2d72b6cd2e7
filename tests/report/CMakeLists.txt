# The report in-process (rigtwin::report): renderers on hand-made ReportData (SVG, figures,
# tables, the page) and the query on a real SQLite file.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_report SOURCES ${TEST_SOURCES} DEPS rigtwin::report spdlog::spdlog LABELS "unit;report")
if(TARGET test_report)
  target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/twin)  # twin_lab.hpp: the small lab
  # render_test.cpp writes its example page into the build folder (build_dir()), as test_app did.
  target_compile_definitions(test_report PRIVATE RIGTWIN_BUILD_DIR="${PROJECT_BINARY_DIR}")
endif()
