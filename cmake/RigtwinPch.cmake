# rigtwin_test_pch(<target> [EIGEN] [JSON]): precompiled headers for a GoogleTest executable. Parsing,
# not code generation, is most of a test TU's compile (GCC 12 -ftime-report on
# engine_invariants_test.cpp: 67 % of its CPU time): gtest.h, Eigen/Core (the rigtwin modules' public
# headers pull it in through model/ or sim/vec3.hpp) and the standard headers the tests use.
# Each executable builds its PCH once and every test TU of it starts from there. Sources from
# outside the test folder (app/src files compiled into test_record) skip it: only test code is
# force-fed gtest. EIGEN adds Eigen/Core (for tests linking a rigtwin module: all of them reach
# Eigen through model/), JSON nlohmann/json.hpp, for the tests that link it.
set(RIGTWIN_TEST_PCH_HEADERS
  <gtest/gtest.h>
  <algorithm> <array> <chrono> <cmath> <cstdint> <cstring> <filesystem> <fstream> <functional> <map>
  <memory> <numbers> <optional> <random> <sstream> <string> <string_view> <thread> <vector>)

function(rigtwin_test_pch target)
  cmake_parse_arguments(ARG "EIGEN;JSON" "" "" ${ARGN})
  set(headers ${RIGTWIN_TEST_PCH_HEADERS})
  if(ARG_EIGEN)
    list(APPEND headers <Eigen/Core>)
  endif()
  if(ARG_JSON)
    list(APPEND headers <nlohmann/json.hpp>)
  endif()
  target_precompile_headers(${target} PRIVATE ${headers})
  # At the end of the folder's CMakeLists.txt, so that sources added after rigtwin_add_test
  # (target_sources of app/src files in tests/app) are seen too. Those must skip the PCH: GCC 12
  # then reports its -Wstringop-overflow false positive inside libstdc++ (report_svg.cpp), which
  # -Werror turns into a failed build.
  # (EVAL: a deferred call's arguments are evaluated when it runs, where ${target} is unset.)
  cmake_language(EVAL CODE "cmake_language(DEFER CALL rigtwin_test_pch_skip_foreign [[${target}]])")
endfunction()

function(rigtwin_test_pch_skip_foreign target)
  get_target_property(sources ${target} SOURCES)
  foreach(src IN LISTS sources)
    cmake_path(ABSOLUTE_PATH src BASE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE abs)
    cmake_path(IS_PREFIX CMAKE_CURRENT_SOURCE_DIR "${abs}" NORMALIZE inside)
    if(NOT inside)
      set_source_files_properties(${src} TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
endfunction()
