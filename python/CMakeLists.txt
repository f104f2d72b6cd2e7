# The Python module `rigtwin` (pybind11, docs/python.md): the database read through rigtwin::db
# (experiments, sensor runs as numpy arrays with their time axis, simulations and their series)
# and scenes run with the embedded DEM core (rigtwin::sim). Built as build/python/rigtwin*.so.
#
# Not under sanitizers: an extension built with -fsanitize=address or thread cannot be loaded
# into the stock /usr/bin/python3 (the sanitizer runtime must be the first library of the
# process), so RIGTWIN_SANITIZE builds (scripts/run-sanitizers.sh, presets asan/tsan) and the
# fuzzing build (RIGTWIN_FUZZ: ASan everywhere) skip the module and its tests.
if(RIGTWIN_SANITIZE OR RIGTWIN_FUZZ)
  message(STATUS "rigtwin: Python module skipped: a sanitized extension (RIGTWIN_SANITIZE=${RIGTWIN_SANITIZE}, "
                 "RIGTWIN_FUZZ=${RIGTWIN_FUZZ}) cannot load into the stock python3")
  return()
endif()

# Debian's interpreter first: its python3-numpy and python3-pandas are the ones the module and
# docs/python.md use; a python3 earlier on PATH (pyenv, a venv) usually has neither.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "rigtwin: Python module skipped: needs python3-dev and pybind11-dev "
                 "(scripts/install-deps.sh); Python3 found: ${Python3_FOUND}, pybind11 found: ${pybind11_FOUND}")
  return()
endif()

# The module is a shared object: the static libraries it links are compiled position-independent.
# -fno-semantic-interposition keeps GCC inlining and calling their functions directly as it does
# without -fPIC (no symbol of ours is meant to be interposed), so the DEM core runs as fast in the
# command as before: sim_engine_bench BM_SettledBed/10000/1, interleaved, 2 cores, 2026-12-22:
# 416, 405, 420 ms without, 414, 417, 418 ms with.
foreach(lib rigtwin_model rigtwin_sim rigtwin_db)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()

file(GLOB PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation of the thin binding layer (minutes of serial LTRANS on 2
# cores for nothing measurable) and no stripping (stack traces keep their names).
pybind11_add_module(rigtwin_python MODULE NO_EXTRAS ${PY_SOURCES})
target_link_libraries(rigtwin_python PRIVATE rigtwin::model rigtwin::sim rigtwin::db nlohmann_json::nlohmann_json
  spdlog::spdlog)
rigtwin_target_defaults(rigtwin_python)
set_target_properties(rigtwin_python PROPERTIES OUTPUT_NAME rigtwin LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
# For tests/python (registered only when these are set and the interpreter has numpy and pandas).
set_property(GLOBAL PROPERTY RIGTWIN_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python)
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pandas" RESULT_VARIABLE rigtwin_py_rc
                OUTPUT_QUIET ERROR_QUIET)
if(rigtwin_py_rc EQUAL 0)
  set_property(GLOBAL PROPERTY RIGTWIN_PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
else()
  message(STATUS "rigtwin: Python tests skipped: ${Python3_EXECUTABLE} lacks numpy or pandas "
                 "(python3-numpy, python3-pandas; scripts/install-deps.sh)")
endif()

# Installed where Debian's python3 looks (prefix /usr, the .deb: /usr/lib/python3/dist-packages);
# under another prefix, add <prefix>/lib/python3/dist-packages to PYTHONPATH (docs/install.md).
install(TARGETS rigtwin_python LIBRARY DESTINATION lib/python3/dist-packages COMPONENT runtime)
