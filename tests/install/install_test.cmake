# CTest check of the installed layout and the CMake package (cmake/RigtwinInstall.cmake):
#  1. `cmake --install` the build into a fresh prefix;
#  2. configure, build and run tests/install/consumer against it (find_package(rigtwin CONFIG
#     COMPONENTS sim), rigtwin::sim, the installed Hertz scene: energy conserved to 1e-3);
#  3. the same consumer asking for a component rigtwin does not have: configure fails, and the
#     message names the component and the ones there are;
#  4. the man pages (where help2man made them);
#  5. the installed command: --version works without a database; `demo --no-twin` from an empty
#     folder reads the installed examples, not the source tree's;
#  6. where the Python module was built (PYTHON: its interpreter): it is installed under
#     lib/python3/dist-packages and, imported from there, opens the demo's database and runs the
#     installed Hertz scene.
# Usage: cmake -DBUILD=<build dir> -DSOURCE=<source dir> -DWORK=<folder> -DGENERATOR=<gen>
#        [-DPYTHON=<python3>] -P install_test.cmake
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix}
                OUTPUT_QUIET ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}): ${err}")
endif()
foreach(f bin/rigtwin include/rigtwin/sim/simulation.hpp lib/cmake/rigtwin/rigtwinConfig.cmake
          lib/cmake/rigtwin/rigtwinConfigVersion.cmake lib/cmake/rigtwin/rigtwinTargets.cmake
          share/rigtwin/examples/experiments/demo-readings.csv share/doc/rigtwin/LICENSE)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# The man pages, where the build made them (help2man found): one per subcommand, and rigtwin.1.
if(MAN)
  foreach(f rigtwin.1 rigtwin-twin.1 rigtwin-twin-run.1 rigtwin-demo.1)
    if(NOT EXISTS ${prefix}/share/man/man1/${f})
      message(FATAL_ERROR "man page not installed: share/man/man1/${f}")
    endif()
  endforeach()
  file(READ ${prefix}/share/man/man1/rigtwin-twin-run.1 page)
  if(NOT page MATCHES "rigtwin-twin-run" OR NOT page MATCHES "replicas")
    message(FATAL_ERROR "rigtwin-twin-run.1 is not `rigtwin twin run --help`: ${page}")
  endif()
endif()

set(consumer ${SOURCE}/tests/install/consumer)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${consumer} -B ${WORK}/consumer -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer configure failed (${rc}): ${out}${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/consumer OUTPUT_VARIABLE out ERROR_VARIABLE err
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer build failed (${rc}): ${out}${err}")
endif()
execute_process(COMMAND ${WORK}/consumer/consumer ${prefix}/share/rigtwin/examples/scenes/hertz_collision.toml
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer run failed (${rc}): ${out}${err}")
endif()
message(STATUS "consumer: ${out}")

execute_process(COMMAND ${CMAKE_COMMAND} -S ${consumer} -B ${WORK}/consumer-bad -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${prefix} -DRIGTWIN_COMPONENT=warp_drive
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(rc EQUAL 0)
  message(FATAL_ERROR "a missing component configured: ${out}")
endif()
if(NOT "${out}${err}" MATCHES "rigtwin has no component 'warp_drive'; its components are: model, sim")
  message(FATAL_ERROR "the missing component's error does not name it: ${out}${err}")
endif()

execute_process(COMMAND ${prefix}/bin/rigtwin --version OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT out MATCHES "^rigtwin [0-9]+\\.[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "rigtwin --version (${rc}): ${out}${err}")
endif()
file(MAKE_DIRECTORY ${WORK}/empty)
execute_process(COMMAND ${prefix}/bin/rigtwin demo --no-twin --dir lab --json WORKING_DIRECTORY ${WORK}/empty
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed rigtwin demo failed (${rc}): ${err}")
endif()
string(JSON examples ERROR_VARIABLE jerr GET "${out}" examples_dir)
if(jerr OR NOT examples STREQUAL "${prefix}/share/rigtwin/examples")
  message(FATAL_ERROR "the installed demo read its examples from '${examples}' (${jerr}), not ${prefix}/share/rigtwin/examples")
endif()
message(STATUS "installed demo: examples from ${examples}")

if(PYTHON)
  file(GLOB module ${prefix}/lib/python3/dist-packages/rigtwin*.so)
  if(NOT module)
    message(FATAL_ERROR "the Python module is not installed under lib/python3/dist-packages")
  endif()
  set(script "import rigtwin, numpy as np
db = rigtwin.open_database('${WORK}/empty/lab/rigtwin-demo.db', read_only=True)
assert len(db.experiments()) > 0
r = rigtwin.run_scene('${prefix}/share/rigtwin/examples/scenes/hertz_collision.toml')
assert r['positions_m'].shape == (2, 3)
print(rigtwin.__file__)")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/lib/python3/dist-packages
                          ${PYTHON} -c "${script}" WORKING_DIRECTORY ${WORK}/empty
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^${prefix}/lib/python3/dist-packages/rigtwin")
    message(FATAL_ERROR "the installed Python module failed (${rc}): ${out}${err}")
  endif()
  message(STATUS "installed Python module: ${out}")
endif()
