# The installed tool (cmake/RigtwinInstall.cmake, docs/install.md): the install prefix and the
# CMake package with a consumer project, and the .deb installed, run and removed (root only).
# Label `install`: they copy the whole build, so the sanitizer presets leave them out.
# The Python module's interpreter where the module is built and can import numpy (python/).
get_property(install_python GLOBAL PROPERTY RIGTWIN_PYTHON_EXECUTABLE)
if(NOT TARGET rigtwin_python)
  set(install_python "")
endif()
add_test(NAME install_prefix_and_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/prefix_test -DGENERATOR=${CMAKE_GENERATOR}
                 -DMAN=$<BOOL:${RIGTWIN_HELP2MAN}> -DPYTHON=${install_python}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_prefix_and_consumer PROPERTIES LABELS "install;cli" TIMEOUT 600)
add_test(NAME install_deb_package
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/deb_test
                 -DCPACK=${CMAKE_CPACK_COMMAND} -DPYTHON=${install_python}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.cmake)
# Alone (RUN_SERIAL): its demo runs the twin on both cores for about two minutes, which would
# slow the timing-sensitive tests beside it (the crash and liveness tests) into flakiness.
set_tests_properties(install_deb_package PROPERTIES LABELS "install;cli" TIMEOUT 900
                     SKIP_REGULAR_EXPRESSION "SKIPPED:" RUN_SERIAL TRUE)
set_tests_properties(install_prefix_and_consumer PROPERTIES RESOURCE_LOCK rigtwin_install)
