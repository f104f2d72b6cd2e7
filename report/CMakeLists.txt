# rigtwin::report — the experiment-versus-simulation page: rendering (svg, figures, tables, html:
# data in, HTML out, no database) and the query that turns a database into report data (query).
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# No unity build (cmake/RigtwinWarnings.cmake): figures, svg and tables each have their own
# finite(), and a batch of the other four files saved 2 of their 17 CPU s (2026-12-17).
rigtwin_add_library(report UNITY_BATCH 0 SOURCES ${REPORT_SOURCES}
  PUBLIC_DEPS rigtwin::twin rigtwin::db
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json)
