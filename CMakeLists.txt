cmake_minimum_required(VERSION 3.25)
project(rigtwin VERSION 0.1.0 DESCRIPTION "Digital twin and DAQ for a three-axis powder-vibration rig" LANGUAGES CXX)

# ccache, when installed, makes rebuilds across build folders (presets) cheap; not required.
find_program(RIGTWIN_CCACHE ccache)
# The test executables' precompiled headers (RIGTWIN_TEST_PCH) are cached only with these
# sloppiness settings (ccache manual, "Precompiled headers"); without them every test TU would miss.
if(RIGTWIN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros "${RIGTWIN_CCACHE}")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RIGTWIN_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(RIGTWIN_NATIVE "Tune for this machine's CPU (-march=native; the `native` preset)" OFF)
# A portable build (RIGTWIN_NATIVE off, the default): runs on any x86-64 CPU of this baseline, and
# the pair loop is compiled for x86-64-v3 and -v4 as well and picked at run time
# (sim/src/kernel_isa.hpp). x86-64-v2 (SSE4.2, POPCNT): every x86-64 CPU since about 2009.
set(RIGTWIN_ARCH "x86-64-v2" CACHE STRING "Baseline instruction set of a portable build (-march=...)")
option(RIGTWIN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RIGTWIN_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(RIGTWIN_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(RIGTWIN_FUZZ "Build libFuzzer harnesses (clang only)" OFF)
option(RIGTWIN_TEST_PCH "Precompiled headers for the test executables (cmake/RigtwinPch.cmake)" ON)
option(RIGTWIN_UNITY "Unity builds of the libraries and test executables (cmake/RigtwinWarnings.cmake)" ON)
# The Python module (python/, docs/python.md): built when pybind11 and Python's headers are found
# (a status message says why not otherwise); never under RIGTWIN_SANITIZE.
option(RIGTWIN_PYTHON "Build the Python module rigtwin (pybind11) in build/python/" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(RigtwinWarnings)
include(RigtwinPch)

# Dependencies: all from Debian 12 packages (see README "Dependencies" for why each).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)          # Asio is header-only
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(NLopt 2.7 REQUIRED)            # the surrogate's hyperparameters and acquisitions (twin/)
# `rigtwin export hdf5` (db/): Debian's serial libhdf5-dev, through its pkg-config file (FindHDF5's C
# component needs the C language enabled, and Debian ships no HDF5 CMake package).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Sanitizer builds keep line tables only (-g1 after RelWithDebInfo's -g): ASan and TSan stack
# traces still name file:line and UBSan reports carry their own source locations, but GCC skips
# the variable-location tracking and type info that full -g costs at -O2 in heavily inlined code
# (the contact kernels). The checks are the same; set RIGTWIN_SANITIZE_DEBUG=-g for locals in gdb.
set(RIGTWIN_SANITIZE_DEBUG "-g1" CACHE STRING "Debug-info level of sanitizer builds (-g1: line tables)")
if(RIGTWIN_SANITIZE)
  add_compile_options(-fsanitize=${RIGTWIN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    ${RIGTWIN_SANITIZE_DEBUG})
  add_link_options(-fsanitize=${RIGTWIN_SANITIZE})
endif()
if(RIGTWIN_NATIVE)
  add_compile_options(-march=native)
elseif(RIGTWIN_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${RIGTWIN_ARCH})
endif()
if(RIGTWIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RIGTWIN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Libraries, one per top-level folder; dependencies run one way:
#   model  <-  sim, daq, db  <-  record (daq + db), twin (sim + daq + db)  <-  report  <-  app
#   monitor (the live page's HTTP server; Boost only)  <-  app
add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(daq)
add_subdirectory(db)
add_subdirectory(record)
add_subdirectory(twin)
add_subdirectory(report)
add_subdirectory(monitor)
add_subdirectory(app)
if(RIGTWIN_PYTHON)
  add_subdirectory(python)
endif()

# Installed layout, the CMake package and the .deb (cmake/RigtwinInstall.cmake, docs/install.md).
include(RigtwinInstall)

if(RIGTWIN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(RIGTWIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RIGTWIN_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
