# The installed layout (GNUInstallDirs), rigtwin's CMake package and its .deb (CPack); included
# by the top-level CMakeLists.txt after every library folder. docs/install.md says how to use it.
#   bin/rigtwin                                  the command (app/CMakeLists.txt)
#   include/rigtwin/<library>/*.hpp              the public headers of each library
#   lib/librigtwin_<library>.a                   the libraries (static: one archive per folder)
#   lib/cmake/rigtwin/                           rigtwinConfig.cmake, its version file, targets
#   share/rigtwin/examples/                      the demo's bundled data, scenes and logs
#   share/doc/rigtwin/                           README, docs/, LICENSE, CHANGELOG, CITATION.cff
#   lib/python3/dist-packages/rigtwin*.so        the Python module, where built (python/CMakeLists.txt)
include(CMakePackageConfigHelpers)

get_property(RIGTWIN_EXPORTED_LIBRARIES GLOBAL PROPERTY RIGTWIN_LIBRARIES)
set(RIGTWIN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rigtwin)
install(EXPORT rigtwinTargets NAMESPACE rigtwin:: DESTINATION ${RIGTWIN_CMAKE_DIR} FILE rigtwinTargets.cmake
        COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rigtwinConfig.cmake.in
  ${PROJECT_BINARY_DIR}/rigtwinConfig.cmake INSTALL_DESTINATION ${RIGTWIN_CMAKE_DIR})
# Same major version: the library API may change between minor versions before 1.0, so 0.x asks
# for the same minor (SameMinorVersion).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rigtwinConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rigtwinConfig.cmake ${PROJECT_BINARY_DIR}/rigtwinConfigVersion.cmake
        DESTINATION ${RIGTWIN_CMAKE_DIR} COMPONENT development)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rigtwin/examples
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/CHANGELOG.md
              ${PROJECT_SOURCE_DIR}/CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# The .deb: `cpack --config build/CPackConfig.cmake -G DEB` after a build. Its Depends come from
# dpkg-shlibdeps (dpkg-dev) on the command's shared libraries; the -dev packages a consumer of the
# CMake package needs are Suggests. A package meant for other machines is built from the
# `portable` preset, not from `release`/`ci` (-march=native).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rigtwin)
set(CPACK_PACKAGE_VENDOR "the rigtwin developers")
set(CPACK_PACKAGE_CONTACT "the rigtwin developers <rigtwin@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The Python module (python/, in /usr/lib/python3/dist-packages) imports numpy when it makes its
# arrays: a Recommends, since the command itself needs neither Python nor numpy.
if(TARGET rigtwin_python)
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy, python3-pandas")
endif()
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libeigen3-dev, libsqlite3-dev, libboost-dev, libspdlog-dev, libtomlplusplus-dev, nlohmann-json3-dev, libnlopt-cxx-dev, cmake")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "${PROJECT_DESCRIPTION}
 rigtwin records displacement sensors of a three-axis powder-vibration rig (serial, TCP, replayed
 logs, a virtual rig), stores experiments, sensor runs and simulations in one SQLite file, and runs
 an embedded DEM core (Hertz-Mindlin, JKR, van der Waals) fed with the measured vibration, after
 Yang et al., Materials 13 (2020). Includes the static libraries, headers and CMake package.")
include(CPack)
