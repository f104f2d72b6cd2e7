# rigtwin::sim — the embedded DEM core (Eq. 9-16, JKR, van der Waals). Needs no hardware and no
# database: model/ only.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(sim SOURCES ${SIM_SOURCES}
  PUBLIC_DEPS rigtwin::model Eigen3::Eigen
  PRIVATE_DEPS OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus spdlog::spdlog)
