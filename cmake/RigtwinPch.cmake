# rigtwin_test_pch(<target>): the precompiled header of the GoogleTest executables. Parsing, not
# code generation, is most of a test TU's compile (GCC 12 -ftime-report on
# engine_invariants_test.cpp: 67 % of its CPU time): gtest.h, Eigen/Core (the rigtwin modules' public
# headers pull it in through model/ or sim/vec3.hpp) and the standard headers the tests use. Every
# test TU starts from there (tests compile only their own folder's sources; the code under test
# comes from the libraries); rigtwin_add_test gives it to every test that links a rigtwin module.
#
# One PCH, built once by a small object library (rigtwin_test_pch) and shared by every test
# executable (REUSE_FROM), not one per executable: the .gch is 180 MB of gtest, Eigen and
# libstdc++ state and ~9 CPU s to build, and the 13 test executables of the ci preset built 13
# identical ones: 157 of the 941 job-seconds of a cold `ci` build (2026-12-17, idle, 2 cores),
# 8 s now. nlohmann/json is no longer in it: only test_app includes it, in two unity batches,
# which parse it for less than a second PCH costs (13 CPU s). GCC accepts a PCH whose build
# differs from the TU's in -D definitions the headers never test (RIGTWIN_SOURCE_DIR, SPDLOG_*,
# BOOST_ALL_NO_LIB) and in optimisation flags, and the TU's flags are the ones that generate code
# (checked: a TU at -ffp-contract=off, as rigtwin::sim makes its users, emits no FMA from an
# inline template of a PCH built without it). Anything that changes what the headers mean
# (-fopenmp, a sanitizer: _OPENMP, __SANITIZE_ADDRESS__) makes GCC refuse the PCH, which CMake's
# -Winvalid-pch and our -Werror turn into a failed build, never into a silently different one.
set(RIGTWIN_TEST_PCH_HEADERS
  <gtest/gtest.h>
  <algorithm> <array> <chrono> <cmath> <cstdint> <cstring> <filesystem> <fstream> <functional> <map>
  <memory> <numbers> <optional> <random> <sstream> <string> <string_view> <thread> <vector>
  <Eigen/Core>)

function(rigtwin_test_pch target)
  if(NOT TARGET rigtwin_test_pch)
    # The PCH's owner compiles one empty file; its compile flags are those of any test (the
    # project's warnings, gtest's definitions, the global ones of the preset).
    set(empty ${PROJECT_BINARY_DIR}/rigtwin_test_pch_empty.cpp)
    if(NOT EXISTS ${empty})
      file(WRITE ${empty} "// The owner of the shared test PCH compiles nothing else (cmake/RigtwinPch.cmake).\n")
    endif()
    add_library(rigtwin_test_pch OBJECT ${empty})
    target_link_libraries(rigtwin_test_pch PRIVATE GTest::gtest Eigen3::Eigen)
    rigtwin_target_defaults(rigtwin_test_pch)
    target_precompile_headers(rigtwin_test_pch PRIVATE ${RIGTWIN_TEST_PCH_HEADERS})
  endif()
  target_precompile_headers(${target} REUSE_FROM rigtwin_test_pch)
endfunction()
