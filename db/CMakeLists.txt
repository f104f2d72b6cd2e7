# rigtwin::db — the one SQLite file: experiments (Eq. 8), sensor runs and simulations.
file(GLOB DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(db SOURCES ${DB_SOURCES}
  PUBLIC_DEPS rigtwin::model SQLite::SQLite3
  PRIVATE_DEPS spdlog::spdlog PkgConfig::HDF5)  # HDF5: hdf5_export.cpp only
# Out of the unity batches (cmake/RigtwinWarnings.cmake): its is_memory() is also run_liveness.cpp's.
set_source_files_properties(src/sqlite.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Out of the batches too: hdf5.h's macros stay out of the other sources.
set_source_files_properties(src/hdf5_export.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
