# rigtwin_target_defaults(<target>): the project's warning set, applied to every
# first-party target. Warnings become errors with -DRIGTWIN_WERROR=ON (CI presets).
# -Wnull-dereference is left out: GCC 12 at -O3 reports false positives inside libstdc++
# (stl_construct.h), which -Werror would turn into failed builds; -Wrestrict likewise fires falsely
# on std::string concatenation at -O3 (GCC bug 105329), so it is switched off.
function(rigtwin_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough -Wno-restrict)
  if(RIGTWIN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# rigtwin_unity(<target> <batch>): a unity build in batches of <batch> files (RIGTWIN_UNITY, on
# by default; 0 or 1: none). On 2 cores a cold `ci` build is CPU-bound from start to end (both
# jobs busy 455 of its 467 s) and has no long chain of dependent steps (objects wait for no
# library, only links do), so its wall time is its compile work / 2; and most of that work was
# not a file's own code but what every file repeats: parsing and -O3 code generation of the same
# gtest, Eigen, Boost.Asio, nlohmann/json, fmt and libstdc++ inline functions and templates.
# A file in a unity target keeps its helpers in an anonymous namespace under names of its own (a
# shared helper goes in a header); a file that cannot is left out with
# SKIP_UNITY_BUILD_INCLUSION, as are files whose separate compile is the point (sim's kernels).
function(rigtwin_unity target batch)
  if(RIGTWIN_UNITY AND batch GREATER 1)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  endif()
endfunction()

# rigtwin_add_library(<name> SOURCES ... DEPS ... [UNITY_BATCH <n>]): one library per top-level
# folder, public headers in <folder>/include/rigtwin/<name>/. Unity batches of 8 unless
# UNITY_BATCH says otherwise (0: none). Cold `ci` build of fbe8b4c's tree, idle, 2 cores,
# 2026-12-17, job-seconds (.ninja_log) of every library file but sim's three kernel factories
# (which stay single): 226 s one file at a time, 105 s in batches of 8 (sim 81 -> 34,
# daq 68 -> 34, twin 47 -> 20, db 20 -> 12, model 9 -> 5). report gained too little to be worth
# it and opts out.
function(rigtwin_add_library name)
  cmake_parse_arguments(ARG "" "UNITY_BATCH" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rigtwin_${name} STATIC ${ARG_SOURCES})
  if(NOT DEFINED ARG_UNITY_BATCH)
    set(ARG_UNITY_BATCH 8)
  endif()
  rigtwin_unity(rigtwin_${name} ${ARG_UNITY_BATCH})
  add_library(rigtwin::${name} ALIAS rigtwin_${name})
  target_include_directories(rigtwin_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(rigtwin_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  rigtwin_target_defaults(rigtwin_${name})
  # Installed as rigtwin::<name> (cmake/rigtwinConfig.cmake.in): the archive under lib/, the
  # headers under include/rigtwin/<name>/, the target in the rigtwinTargets export set.
  set_target_properties(rigtwin_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME rigtwin_${name})
  install(TARGETS rigtwin_${name} EXPORT rigtwinTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT development)
  set_property(GLOBAL APPEND PROPERTY RIGTWIN_LIBRARIES ${name})
endfunction()

# rigtwin_add_test(<name> LABELS ... SOURCES ... DEPS ... [UNITY_BATCH <n>]): one GoogleTest
# executable per module, each test registered with CTest and labelled. Unity batches of 6 unless
# UNITY_BATCH says otherwise: a test file's own code is small beside the gtest, Eigen and
# libstdc++ instantiations every file repeated at -O3. Same build as above: test_sim's 12 files
# 68 s one at a time, 18 s in two batches; the objects of all 13 test executables 306 -> 136 s
# (and their PCHs 157 -> 8 s: one shared, cmake/RigtwinPch.cmake). One batch per executable
# would save a few seconds more, at the price of recompiling all of it for each edited file.
function(rigtwin_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT;UNITY_BATCH" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(STATUS "rigtwin: ${name} has no test sources yet")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  rigtwin_target_defaults(${name})
  if(NOT DEFINED ARG_UNITY_BATCH)
    set(ARG_UNITY_BATCH 6)
  endif()
  rigtwin_unity(${name} ${ARG_UNITY_BATCH})
  # The shared test PCH (cmake/RigtwinPch.cmake) for every test of a rigtwin module; the one test
  # that links none (test_app_browser: gtest and the standard library, one file) parses its
  # headers itself, cheaper than building a PCH for one file.
  if(RIGTWIN_TEST_PCH)
    foreach(dep IN LISTS ARG_DEPS)
      if(dep MATCHES "^rigtwin::")
        rigtwin_test_pch(${name})
        break()
      endif()
    endforeach()
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  # gtest_discover_tests flattens a list value inside PROPERTIES, so only the first label of a
  # list would reach CTest. Hence: the kind label (unit, long or stress — the one the default
  # suite filters on) goes on each discovered test; every other label (module, physics, io,
  # cli ...) goes on the test directory, which CTest applies to all tests in it.
  set(kind "")
  foreach(label IN LISTS ARG_LABELS)
    if(label MATCHES "^(unit|long|stress)$")
      if(kind)
        message(FATAL_ERROR "${name}: give one of unit/long/stress, got '${ARG_LABELS}'")
      endif()
      set(kind ${label})
    else()
      set_property(DIRECTORY APPEND PROPERTY LABELS ${label})
    endif()
  endforeach()
  if(NOT kind)
    set(kind unit)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS ${kind} TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()
