# DEM core tests. Data files under data/ are read through RIGTWIN_SIM_TEST_DATA (absolute path).
# *_long_test.cpp (settled beds, vibration at Gamma = 10, Desmond & Weeks RCP) go into
# test_sim_long, labelled "long"
# so the default run skips them: ctest -L long runs them.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_long_test.cpp)
file(GLOB STRESS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_stress_test.cpp)
if(LONG_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${LONG_TEST_SOURCES})
endif()
if(STRESS_TEST_SOURCES)
  list(REMOVE_ITEM TEST_SOURCES ${STRESS_TEST_SOURCES})
endif()
# rigtwin::sim_internal: pair_batch_test reads the private pair table (sim/src/pair_table.hpp).
rigtwin_add_test(test_sim SOURCES ${TEST_SOURCES} DEPS rigtwin::sim_internal LABELS "unit;sim;physics" TIMEOUT 300)
if(TARGET test_sim)
  target_compile_definitions(test_sim PRIVATE RIGTWIN_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
rigtwin_add_test(test_sim_long SOURCES ${LONG_TEST_SOURCES} DEPS rigtwin::sim LABELS "long;sim" TIMEOUT 1800)
# *_stress_test.cpp (issue 6: time-step sweep, Gamma = 20, six decades of Young's modulus, size
# ratio 5, JKR + vdW at 10 um, 1e6 steps, fuzzed scenes, threads and restart): label "stress",
# `ctest --preset stress`, under 15 minutes on the 2-core CI machine.
rigtwin_add_test(test_sim_stress SOURCES ${STRESS_TEST_SOURCES} DEPS rigtwin::sim LABELS "stress;sim" TIMEOUT 900)
