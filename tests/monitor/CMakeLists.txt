# The monitor's HTTP server (rigtwin::monitor) on real loopback sockets: routes, the event
# stream, the token, and what a hostile or broken client gets (malformed and oversized requests,
# a client that never reads, too many clients, fuzzed request lines).
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_monitor SOURCES ${TEST_SOURCES} DEPS rigtwin::monitor rigtwin::daq rigtwin::model Threads::Threads LABELS "unit;io;monitor;security")
target_include_directories(test_monitor PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
