# A project outside rigtwin's tree that uses its installed CMake package (tests/install/
# install_test.cmake builds it against a fresh install prefix): what docs/install.md tells a lab
# to write.
cmake_minimum_required(VERSION 3.25)
project(rigtwin_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(RIGTWIN_COMPONENT sim CACHE STRING "the component asked for (the test asks for a missing one too)")
find_package(rigtwin 0.1 CONFIG REQUIRED COMPONENTS ${RIGTWIN_COMPONENT})
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rigtwin::sim)
