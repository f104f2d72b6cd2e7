# daq tests: parsers and the virtual rig in memory; serial over real pseudo-terminals, TCP over
# loopback, replay of real files (label io). Each test is bounded to a few seconds.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# *_long_test.cpp (label "long", excluded from the default run) form their own executable.
file(GLOB LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_long_test.cpp)
if(LONG_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${LONG_TEST_SOURCES})
endif()
rigtwin_add_test(test_daq SOURCES ${TEST_SOURCES} DEPS rigtwin::daq LABELS "unit;daq;io")
if(TARGET test_daq)
  target_compile_definitions(test_daq PRIVATE RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
rigtwin_add_test(test_daq_long SOURCES ${LONG_TEST_SOURCES} DEPS rigtwin::daq LABELS "long;daq"
  TIMEOUT 600)
