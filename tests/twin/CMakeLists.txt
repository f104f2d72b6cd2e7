# The twin in-process (rigtwin::twin): the scaling rule, the typed scenes, the measured
# vibration, reuse by content hash and the batch runner, on real SQLite files and small real DEM
# runs.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_twin SOURCES ${TEST_SOURCES} DEPS rigtwin::twin LABELS "unit;twin")
