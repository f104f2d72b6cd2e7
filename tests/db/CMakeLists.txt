file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rigtwin_add_test(test_db SOURCES ${TEST_SOURCES} DEPS rigtwin::db LABELS "unit;db;io")
