# rigtwin::report — the experiment-versus-simulation page: rendering (svg, figures, tables, html:
# data in, HTML out, no database) and the query that turns a database into report data (query).
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# No unity build: measured, four files in one batch cost what they cost one at a time (15.1 vs
# 17.5 CPU s, within the noise), and figures, svg and tables each have their own finite().
rigtwin_add_library(report UNITY_BATCH 0 SOURCES ${REPORT_SOURCES}
  PUBLIC_DEPS rigtwin::twin rigtwin::db
  PRIVATE_DEPS spdlog::spdlog)
