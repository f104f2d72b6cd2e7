# Google Benchmark programs. Speed is measured here, never in unit tests.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rigtwin::model rigtwin::sim rigtwin::daq rigtwin::db benchmark::benchmark spdlog::spdlog)
  rigtwin_target_defaults(${name})
endforeach()

# Run time against error (issue 6): a plain program printing one JSON document, not a Google
# Benchmark (each point is one timed run, not a repeated loop).
add_executable(accuracy_pareto accuracy_pareto.cpp)
target_link_libraries(accuracy_pareto PRIVATE rigtwin::model rigtwin::sim nlohmann_json::nlohmann_json spdlog::spdlog)
rigtwin_target_defaults(accuracy_pareto)
if(RIGTWIN_BUILD_TESTS)
  # ~4 s: in the default suite (label bench).
  add_test(NAME accuracy_pareto_smoke
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:accuracy_pareto> -P ${CMAKE_CURRENT_SOURCE_DIR}/pareto_smoke.cmake)
  set_tests_properties(accuracy_pareto_smoke PROPERTIES LABELS "bench" TIMEOUT 60)
endif()

# Yang et al. 2020 Table 1 checked (issue 14): overlap under the bed's weight for the paper's k_n;
# prints one JSON document (docs/paper_table1.json).
add_executable(paper_table1 paper_table1.cpp)
target_link_libraries(paper_table1 PRIVATE nlohmann_json::nlohmann_json)
rigtwin_target_defaults(paper_table1)

# Finite size and the twin's run time against its error (issue 14): bench/twin_size_study.py runs
# `rigtwin twin run` at several sizes / steps / caps and prints one JSON document
# (docs/twin_size.json). The smoke check (~50 s on an idle 2-core machine) is in the default suite.
if(RIGTWIN_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME twin_size_study_smoke
             COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE}
                     -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/twin_size_study.py -DEXE=$<TARGET_FILE:rigtwin>
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/twin_size_smoke
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/twin_size_smoke.cmake)
    set_tests_properties(twin_size_study_smoke PROPERTIES LABELS "bench" TIMEOUT 240)
  endif()
endif()
