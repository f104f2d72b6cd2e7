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

# rigtwin_add_library(<name> SOURCES ... DEPS ...): one library per top-level
# folder, public headers in <folder>/include/rigtwin/<name>/.
function(rigtwin_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rigtwin_${name} STATIC ${ARG_SOURCES})
  add_library(rigtwin::${name} ALIAS rigtwin_${name})
  target_include_directories(rigtwin_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(rigtwin_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  rigtwin_target_defaults(rigtwin_${name})
endfunction()

# rigtwin_add_test(<name> LABELS ... SOURCES ... DEPS ...): one GoogleTest
# executable per module, each test registered with CTest and labelled.
function(rigtwin_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(STATUS "rigtwin: ${name} has no test sources yet")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  rigtwin_target_defaults(${name})
  if(RIGTWIN_TEST_PCH)
    set(pch_options "")
    foreach(dep IN LISTS ARG_DEPS)
      if(dep MATCHES "^rigtwin::")
        list(APPEND pch_options EIGEN)
      elseif(dep STREQUAL "nlohmann_json::nlohmann_json")
        list(APPEND pch_options JSON)
      endif()
    endforeach()
    list(REMOVE_DUPLICATES pch_options)
    rigtwin_test_pch(${name} ${pch_options})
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
