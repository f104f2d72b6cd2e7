# rigtwin::report — the experiment-versus-simulation page: rendering (svg, figures, tables, html:
# data in, HTML out, no database) and the query that turns a database into report data (query).
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(report SOURCES ${REPORT_SOURCES}
  PUBLIC_DEPS rigtwin::twin rigtwin::db
  PRIVATE_DEPS spdlog::spdlog)
