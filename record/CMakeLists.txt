# rigtwin::record — the recording loop behind `rigtwin daq record`: a daq::SampleSource into a
# db::SensorRunWriter on two threads joined by a bounded queue. The one place daq/ meets db/.
file(GLOB RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(record SOURCES ${RECORD_SOURCES}
  PUBLIC_DEPS rigtwin::daq rigtwin::db
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
