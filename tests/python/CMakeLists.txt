# The Python module's tests (python/, docs/python.md), with the Debian interpreter the module was
# built for: make_lab.py makes a real lab database with the built rigtwin (the fixture, once),
# test_rigtwin.py checks the module's values against the command's own output, test_docs.py runs
# every example of docs/python.md. Registered only when the module is built (never under
# RIGTWIN_SANITIZE: a sanitized extension cannot load into the stock python3, python/CMakeLists.txt).
get_property(py GLOBAL PROPERTY RIGTWIN_PYTHON_EXECUTABLE)
get_property(module_dir GLOBAL PROPERTY RIGTWIN_PYTHON_MODULE_DIR)
set(lab ${CMAKE_CURRENT_BINARY_DIR}/lab)
set(env "PYTHONPATH=${module_dir}" "RIGTWIN_LAB=${lab}" "RIGTWIN_BINARY=$<TARGET_FILE:rigtwin>"
        "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python_lab COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/make_lab.py $<TARGET_FILE:rigtwin>
                                 ${PROJECT_SOURCE_DIR} ${lab})
set_tests_properties(python_lab PROPERTIES FIXTURES_SETUP rigtwin_python_lab LABELS "python;cli;io" TIMEOUT 300)
add_test(NAME python_module COMMAND ${py} -m unittest -v test_rigtwin WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME python_docs COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/test_docs.py ${PROJECT_SOURCE_DIR}/docs/python.md)
set_tests_properties(python_module python_docs PROPERTIES FIXTURES_REQUIRED rigtwin_python_lab
                     ENVIRONMENT "${env}" LABELS "python;cli" TIMEOUT 300)
