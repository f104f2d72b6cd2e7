# DEM core tests. Data files under data/ are read through RIGTWIN_SIM_TEST_DATA (absolute path).
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_sim SOURCES ${TEST_SOURCES} DEPS rigtwin::sim LABELS "unit;sim" TIMEOUT 300)
if(TARGET test_sim)
  target_compile_definitions(test_sim PRIVATE RIGTWIN_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
