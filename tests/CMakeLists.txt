# Tests mirror the source folders. Labels: unit, physics (analytic checks), invariant, golden,
# determinism, io (real files, sockets, ptys), cli, long and stress (excluded from the default run).
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(module model sim daq db record twin report monitor app install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The Python module's tests (tests/python/CMakeLists.txt), when the module and numpy/pandas are there.
get_property(rigtwin_python_for_tests GLOBAL PROPERTY RIGTWIN_PYTHON_EXECUTABLE)
if(TARGET rigtwin_python AND rigtwin_python_for_tests)
  add_subdirectory(python)
endif()
