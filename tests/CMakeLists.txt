# Tests mirror the source folders. Labels: unit, physics (analytic checks), invariant, golden,
# determinism, io (real files, sockets, ptys), cli, long and stress (excluded from the default run).
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(module model sim daq db record twin report monitor app install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
