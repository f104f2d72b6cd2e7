# libFuzzer harnesses (-DRIGTWIN_FUZZ=ON, clang only; scripts/run-fuzz.sh builds them in
# build-fuzz and runs each for a fixed time). The whole build is then instrumented with
# -fsanitize=fuzzer-no-link,address,undefined (set in the top-level CMakeLists.txt); each harness
# links libFuzzer's main. Seeds live in fuzz/corpus/<target>/.
set(RIGTWIN_FUZZ_TARGETS fuzz_log_line fuzz_fixed_width fuzz_replay fuzz_scene fuzz_cli_values)
foreach(target IN LISTS RIGTWIN_FUZZ_TARGETS)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
target_link_libraries(fuzz_log_line PRIVATE rigtwin::daq)
target_link_libraries(fuzz_fixed_width PRIVATE rigtwin::daq)
target_link_libraries(fuzz_replay PRIVATE rigtwin::daq)
# The scene parser and what it validates with, not the whole DEM core (kernels take long to build):
# sim/CMakeLists.txt lists those sources; the harness itself needs the public headers only (a
# harness that includes a private header links rigtwin::sim_internal instead).
target_sources(fuzz_scene PRIVATE ${RIGTWIN_SIM_SCENE_SOURCES})
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(fuzz_scene PRIVATE rigtwin::model Eigen3::Eigen tomlplusplus::tomlplusplus spdlog::spdlog)
# The CLI's value parsers live in the app; compile them in.
target_sources(fuzz_cli_values PRIVATE ${PROJECT_SOURCE_DIR}/app/src/cli_util.cpp)
target_include_directories(fuzz_cli_values PRIVATE ${PROJECT_SOURCE_DIR}/app/src)
target_link_libraries(fuzz_cli_values PRIVATE rigtwin::daq nlohmann_json::nlohmann_json)
add_custom_target(fuzz DEPENDS ${RIGTWIN_FUZZ_TARGETS})
