# The twin in-process (rigtwin::twin): the scaling rule, the typed scenes, the measured
# vibration, content-hash reuse and the batch runner, on real SQLite files in temporary folders
# and real (small) DEM runs.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_twin SOURCES ${TEST_SOURCES} DEPS rigtwin::twin spdlog::spdlog LABELS "unit;twin")
