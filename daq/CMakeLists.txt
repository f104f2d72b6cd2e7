# rigtwin::daq — sensor sources (serial, TCP, replay, virtual rig), the log format and the
# vibration estimators. model/ only; storing samples is db/'s job, wired together in app/.
file(GLOB DAQ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(daq SOURCES ${DAQ_SOURCES}
  PUBLIC_DEPS rigtwin::model Eigen3::Eigen Boost::headers Threads::Threads
  PRIVATE_DEPS spdlog::spdlog)
# Out of the unity batches (cmake/RigtwinWarnings.cmake): its backoff_from() is also serial_source.cpp's.
set_source_files_properties(src/tcp_source.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
