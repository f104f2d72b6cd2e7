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

# The paper's grid (Fig. 7-9) and Table 1's linear spring run with the twin (issue 14): a Python
# (stdlib) script over the rigtwin binary, printing one JSON document (docs/paper_grid.json).
# The smoke test (~5-20 s, labels bench and long) runs a 2-point grid and one k_n on a 160-particle bed;
# the size study's smoke (~50 s idle) runs two sizes of one replica (docs/twin_size.json is the study).
if(RIGTWIN_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME paper_grid_smoke
             COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/paper_grid.py
                     -DEXE=$<TARGET_FILE:rigtwin> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/paper_grid_smoke
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/paper_grid_smoke.cmake)
    # label long as well: it runs the rigtwin binary, several times slower in the sanitizer builds that
    # run the default suite again (.ci/run); `ctest --preset long -R smoke` runs both smokes.
    set_tests_properties(paper_grid_smoke PROPERTIES LABELS "bench;long" TIMEOUT 300)
    add_test(NAME twin_size_study_smoke
             COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE}
                     -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/twin_size_study.py -DEXE=$<TARGET_FILE:rigtwin>
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/twin_size_smoke
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/twin_size_smoke.cmake)
    set_tests_properties(twin_size_study_smoke PROPERTIES LABELS "bench;long" TIMEOUT 600)
    # The live monitor's load benchmark (issue 17, docs/monitor.md "Measured") on a small log:
    # that it runs and reports, not its figures (~15 s).
    add_test(NAME monitor_load_smoke
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/monitor_load.py --rigtwin $<TARGET_FILE:rigtwin>
                     --repeats 2 --rows 20000 --latency-s 3)
    set_tests_properties(monitor_load_smoke PROPERTIES LABELS "bench;long" TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "\"ratio_u\"")
  endif()
endif()
