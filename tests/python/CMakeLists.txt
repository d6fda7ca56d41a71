# The Python package (python/): its API against the scole program, the example scripts that
# need no DDS, and a Python controller swapped in live for the C++ one (DDS domain 74, apart
# from the other multi-process tests').
if(NOT SCOLE_PYTHON)
  return()
endif()
set(scole_py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SCOLE_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
add_test(NAME python.api
  COMMAND ${SCOLE_PYTHON_EXECUTABLE_FOR_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/test_api.py)
add_test(NAME python.examples
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples_test.sh ${SCOLE_PYTHON_EXECUTABLE_FOR_TESTS}
          ${SCOLE_SOURCE_DIR})
add_test(NAME python.controller_live_swap
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_controller_test.sh ${CMAKE_BINARY_DIR}
          ${SCOLE_SOURCE_DIR} ${SCOLE_PYTHON_EXECUTABLE_FOR_TESTS} 74)
add_test(NAME python.installed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_test.sh ${CMAKE_BINARY_DIR}
          ${SCOLE_PYTHON_EXECUTABLE_FOR_TESTS})
set_tests_properties(python.api python.examples python.installed PROPERTIES TIMEOUT 300 ENVIRONMENT "${scole_py_env}")
set_tests_properties(python.controller_live_swap PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE
                     ENVIRONMENT "${scole_py_env}")
