# rigtwin::monitor — the live monitor of issue 17: rigtwin's one listening socket, a read-only
# HTTP/1.1 server (Boost.Beast, part of Debian's Boost headers) for the page, /api/status and the
# Server-Sent Events stream. It depends on nothing of rigtwin's yet; the status it serves is the
# caller's (app/).
file(GLOB MONITOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(monitor SOURCES ${MONITOR_SOURCES}
  PRIVATE_DEPS Boost::headers Threads::Threads)
