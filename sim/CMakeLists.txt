# rigtwin::sim — the embedded DEM core (Eq. 9-16, JKR, van der Waals). Needs no hardware and no
# database: model/ only.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rigtwin_add_library(sim SOURCES ${SIM_SOURCES}
  PUBLIC_DEPS rigtwin::model Eigen3::Eigen
  PRIVATE_DEPS OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus spdlog::spdlog)
# No fused multiply-add contraction: with -march=native GCC would fuse a*b+c in some places and
# not in their mirror images, breaking the bitwise Newton's-third-law, i<->j swap and
# thread-count-independence guarantees (tests/sim/engine_invariants_test.cpp). PUBLIC so code
# that instantiates the contact-law templates is compiled the same way.
target_compile_options(rigtwin_sim PUBLIC -ffp-contract=off)
# The pair loop's clones for newer instruction sets in a portable build (src/kernel_isa.hpp);
# PUBLIC so every translation unit that instantiates a kernel (tests included) sees the same one.
if(NOT RIGTWIN_NATIVE)
  target_compile_definitions(rigtwin_sim PUBLIC RIGTWIN_KERNEL_CLONES_ON)
endif()
# sqrt without the errno branch (we never read errno): a plain sqrtsd in the contact loop. It
# changes no result bits (IEEE sqrt is exact-rounded either way).
target_compile_options(rigtwin_sim PRIVATE -fno-math-errno)

# rigtwin::sim_internal: the engine's private headers (sim/src) for the tests, benchmarks and
# fuzzers that check its internals (e.g. the pair table, the batched pair loop) — the one way in,
# so a `../../sim/src/...` path never appears outside sim/. Application code uses rigtwin::sim.
add_library(rigtwin_sim_internal INTERFACE)
add_library(rigtwin::sim_internal ALIAS rigtwin_sim_internal)
target_include_directories(rigtwin_sim_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rigtwin_sim_internal INTERFACE rigtwin::sim)
# The scene parser and what it validates with, for fuzz/fuzz_scene, which compiles these alone
# (not the whole DEM core: the kernels take long to build). They find their private headers
# beside them.
set(RIGTWIN_SIM_SCENE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/scene.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/config.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/catalogue_material.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/text_io.cpp PARENT_SCOPE)
# Unity batches (cmake/RigtwinWarnings.cmake) for all but the three kernel factories, whose
# separate compiles are the point: one normal law each, 24 kernels and ~33 CPU s per file, which
# run beside the rest (in one batch they would be one 100-s compile at the end of the sim
# library). build.cpp stays out too: its cPi and fmt() are also measure.cpp's and
# stage_runner.cpp's.
set_source_files_properties(src/kernel_factory_hertz_brilliantov.cpp src/kernel_factory_hertz_mindlin.cpp
  src/kernel_factory_linear.cpp src/build.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
