# rigtwin::twin — the measured vibration turned into DEM runs: the scaling rule (scene.hpp), the
# measured vibration of an experiment (vibration.hpp), settle-once beds (bed.hpp), one twin run
# (run.hpp), an experiment's twin (experiment.hpp) and the batch runner (batch.hpp). Takes a
# db::Connection& and a TwinContext (folder, code version) as values; knows no command line.
file(GLOB TWIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(twin SOURCES ${TWIN_SOURCES}
  PUBLIC_DEPS rigtwin::model rigtwin::sim rigtwin::daq rigtwin::db
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads NLopt::nlopt)
