# rigtwin::db — the one SQLite file: experiments (Eq. 8), sensor runs and simulations.
file(GLOB DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(db SOURCES ${DB_SOURCES}
  PUBLIC_DEPS rigtwin::model SQLite::SQLite3
  PRIVATE_DEPS spdlog::spdlog)
# Out of the unity batches (cmake/RigtwinWarnings.cmake): its is_memory() is also run_liveness.cpp's.
set_source_files_properties(src/sqlite.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
