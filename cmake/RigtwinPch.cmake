# rigtwin_test_pch(<target> [EIGEN] [JSON]): precompiled headers for a GoogleTest executable. Parsing,
# not code generation, is most of a test TU's compile (GCC 12 -ftime-report on
# engine_invariants_test.cpp: 67 % of its CPU time): gtest.h, Eigen/Core (the rigtwin modules' public
# headers pull it in through model/ or sim/vec3.hpp) and the standard headers the tests use.
# Each executable builds its PCH once and every test TU of it starts from there (tests compile
# only their own folder's sources; the code under test comes from the libraries). EIGEN adds Eigen/Core (for tests linking a rigtwin module: all of them reach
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
endfunction()
