# Google Benchmark programs. Speed is measured here, never in unit tests.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rigtwin::model rigtwin::sim rigtwin::daq rigtwin::db benchmark::benchmark)
  rigtwin_target_defaults(${name})
endforeach()
