# The twin in-process (rigtwin::twin): the scaling rule, the typed scenes, the measured
# vibration, content-hash reuse and the batch runner, on real SQLite files in temporary folders
# and real (small) DEM runs.
# *_long_test.cpp (a 90-cycle run whose first third predicts its last, issue 14) go into
# test_twin_long, labelled "long": ctest -L long runs them.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_long_test.cpp)
if(LONG_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${LONG_TEST_SOURCES})
endif()
# 300 s, not the default 120: the calibration's coverage test (5 draws, 14 rounds each) takes ~30 s
# under ASan on 2 cores, the batch-twin tests up to a minute; a slower CI sitting must not time out.
rigtwin_add_test(test_twin SOURCES ${TEST_SOURCES} DEPS rigtwin::twin spdlog::spdlog LABELS "unit;twin" TIMEOUT 300)
rigtwin_add_test(test_twin_long SOURCES ${LONG_TEST_SOURCES} DEPS rigtwin::twin spdlog::spdlog LABELS "long;twin"
                 TIMEOUT 1800)
# bayes_opt_initial_test.cpp reads the DEM grid of docs/optimize_grid.json from the source tree.
target_compile_definitions(test_twin PRIVATE RIGTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
