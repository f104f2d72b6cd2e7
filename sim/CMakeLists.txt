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
# sqrt without the errno branch (we never read errno): a plain sqrtsd in the contact loop. It
# changes no result bits (IEEE sqrt is exact-rounded either way).
target_compile_options(rigtwin_sim PRIVATE -fno-math-errno)
