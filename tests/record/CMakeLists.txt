# The recorder's reader/writer threads in-process (rigtwin::record), without the DEM core (cheap
# under TSan): real virtual sources, a real SQLite file, signals, a full "disk".
rigtwin_add_test(test_record SOURCES recorder_threads_test.cpp DEPS rigtwin::record rigtwin::monitor spdlog::spdlog
  SQLite::SQLite3 LABELS "unit;record;io")
if(TARGET test_record)
  target_include_directories(test_record PRIVATE ${PROJECT_SOURCE_DIR}/tests/app)  # run_cli.hpp: TempDir
  target_compile_definitions(test_record PRIVATE RIGTWIN_BINARY="$<TARGET_FILE:rigtwin>")
endif()
