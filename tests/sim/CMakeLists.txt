# DEM core tests. Data files under data/ are read through RIGTWIN_SIM_TEST_DATA (absolute path).
# *_long_test.cpp (settled beds, vibration at Gamma = 10) go into test_sim_long, labelled "long"
# so the default run skips them: ctest -L long runs them.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_long_test.cpp)
if(LONG_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${LONG_TEST_SOURCES})
endif()
rigtwin_add_test(test_sim SOURCES ${TEST_SOURCES} DEPS rigtwin::sim LABELS "unit;sim;physics" TIMEOUT 300)
if(TARGET test_sim)
  target_compile_definitions(test_sim PRIVATE RIGTWIN_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
rigtwin_add_test(test_sim_long SOURCES ${LONG_TEST_SOURCES} DEPS rigtwin::sim LABELS "long;sim" TIMEOUT 1800)
